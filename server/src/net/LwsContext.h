// LwsContext: owns one lws_context (RAII): created from a filled lws_context_creation_info,
// destroyed (closing every connection, with their CLOSED callbacks) in the destructor. Move-only.
#pragma once

#include <libwebsockets.h>

namespace vicinity::net {

class LwsContext {
 public:
  // Throws std::runtime_error when libwebsockets cannot create it (e.g. the port is in use).
  explicit LwsContext(const lws_context_creation_info& info);
  ~LwsContext();
  LwsContext(const LwsContext&) = delete;
  LwsContext& operator=(const LwsContext&) = delete;

  lws_context* get() const { return context_; }

 private:
  lws_context* context_ = nullptr;
};

}  // namespace vicinity::net

#include "net/LwsContext.h"

#include <stdexcept>
#include <string>

namespace vicinity::net {

LwsContext::LwsContext(const lws_context_creation_info& info) : context_(lws_create_context(&info)) {
  if (!context_)
    throw std::runtime_error("libwebsockets could not start a server on " +
                             std::string(info.iface ? info.iface : "*") + ":" + std::to_string(info.port));
}

LwsContext::~LwsContext() {
  if (context_) lws_context_destroy(context_);
}

}  // namespace vicinity::net

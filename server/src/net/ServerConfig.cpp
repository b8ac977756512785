#include "net/ServerConfig.h"

namespace vicinity::net {

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace vicinity::net

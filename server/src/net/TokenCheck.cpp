#include "net/TokenCheck.h"

namespace vicinity::net {

bool constant_time_equal(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b.empty() ? 0 : b[i % b.size()]);
  return diff == 0;
}

bool token_ok(const std::string& expected, std::string_view authorization, std::optional<std::string_view> query_token) {
  if (expected.empty()) return true;
  bool ok = false;
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization.size() > kBearer.size() && authorization.substr(0, kBearer.size()) == kBearer)
    ok |= constant_time_equal(authorization.substr(kBearer.size()), expected);
  if (query_token) ok |= constant_time_equal(*query_token, expected);
  return ok;
}

}  // namespace vicinity::net

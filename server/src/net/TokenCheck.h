// TokenCheck: whether a request carries the server's token, as "Authorization: Bearer T" or as
// the query argument "token=T" (for browsers' WebSocket API, which cannot set headers). The
// comparison takes the same time wherever the strings differ. Pure; any thread.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace vicinity::net {

// `expected` empty: no token configured, everything passes.
bool token_ok(const std::string& expected, std::string_view authorization, std::optional<std::string_view> query_token);

bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace vicinity::net

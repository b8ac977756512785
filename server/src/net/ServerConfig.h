// ServerConfig: everything `vicinity serve` can set about the server, with the documented
// defaults (docs/SERVER.md): where it listens and serves from, its token and threads, and the
// sessions' own settings. Plain data, filled by app/ServeCommand.cpp.
#pragma once

#include <filesystem>
#include <string>

#include "session/SessionConfig.h"

namespace vicinity::net {

struct ServerConfig {
  std::string host = "127.0.0.1";  // any other address needs a token
  int port = 8080;                 // 0: the system picks a free one (printed on start)
  std::filesystem::path web_dir;   // static client; must exist
  std::filesystem::path data_dir;  // reserved for the REST issue (bake outputs); empty: none
  std::string token;               // empty: no token (only allowed on loopback)
  int threads = 0;                 // render worker threads; 0: all cores
  int max_sessions = 16;
  session::SessionConfig session;  // what every session may do
};

// Loopback addresses, where no token is required: 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& host);

}  // namespace vicinity::net

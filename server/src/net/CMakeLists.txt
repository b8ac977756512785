# net: the transport behind `vicinity serve`, the one place libwebsockets is used: the service
# loop, WebSocket connections carrying session/'s messages, static files, GET /metrics, the
# token check, the REST workers (running api/ off the event loop) (docs/SERVER.md).
# `make test` checks that no other folder includes libwebsockets (tests/integration/test_layout.py).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LWS REQUIRED IMPORTED_TARGET libwebsockets)

add_library(vicinity_net STATIC
  HttpRoutes.cpp
  LwsContext.cpp
  Server.cpp
  ServerConfig.cpp
  StaticFiles.cpp
  TokenCheck.cpp
  WorkerThreads.cpp)
target_link_libraries(vicinity_net PUBLIC vicinity_session vicinity_api vicinity_catalog TBB::tbb PkgConfig::LWS)

if(VICINITY_TESTS)
  vicinity_add_test(net_tests
    SOURCES StaticFiles_test.cpp TokenCheck_test.cpp
    LIBS vicinity_net)
endif()

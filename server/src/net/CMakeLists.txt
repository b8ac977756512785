# net: the render server: libwebsockets (service loop, WebSocket sessions, static files,
# /metrics), the per-session state and its scheduling, message validation, bake progress pushes,
# the REST workers (running api/ off the event loop) and the TBB render pool (docs/SERVER.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LWS REQUIRED IMPORTED_TARGET libwebsockets)

add_library(vicinity_net STATIC
  BakeProgressFeed.cpp
  HttpRoutes.cpp
  LwsContext.cpp
  MessageValidation.cpp
  Metrics.cpp
  ProcessMetrics.cpp
  RenderScheduler.cpp
  Server.cpp
  ServerConfig.cpp
  Session.cpp
  SessionFrames.cpp
  SessionLiveAo.cpp
  SessionState.cpp
  StaticFiles.cpp
  TokenCheck.cpp
  WelcomeMessage.cpp
  WorkerThreads.cpp)
target_link_libraries(vicinity_net PUBLIC vicinity_api vicinity_catalog vicinity_live vicinity_render vicinity_codec vicinity_proto TBB::tbb PkgConfig::LWS)

if(VICINITY_TESTS)
  vicinity_add_test(net_tests
    SOURCES BakeProgressFeed_test.cpp SessionState_test.cpp Session_test.cpp MessageValidation_test.cpp StaticFiles_test.cpp TokenCheck_test.cpp Metrics_test.cpp
            ProcessMetrics_test.cpp SessionFrames_test.cpp RenderScheduler_test.cpp
    LIBS vicinity_net vicinity_imageio)
endif()

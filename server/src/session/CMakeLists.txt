# session: one viewer's session apart from the transport (no libwebsockets here): its messages
# validated, its scheduling state (one render in flight, the newest request wins), the frames
# and overlays it sends, the Welcome, live AO and bake progress it is told, the render pool it
# queues on and the server's metrics (docs/SERVER.md). net/ carries its bytes.
add_library(vicinity_session STATIC
  BakeProgressFeed.cpp
  MessageValidation.cpp
  Metrics.cpp
  ProcessMetrics.cpp
  RenderScheduler.cpp
  Session.cpp
  SessionFrames.cpp
  SessionLiveAo.cpp
  SessionRender.cpp
  SessionSteps.cpp
  SessionState.cpp
  WelcomeMessage.cpp)
target_link_libraries(vicinity_session PUBLIC vicinity_api vicinity_catalog vicinity_live vicinity_render vicinity_codec vicinity_proto TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(session_tests
    SOURCES BakeProgressFeed_test.cpp SessionState_test.cpp Session_test.cpp MessageValidation_test.cpp Metrics_test.cpp
            ProcessMetrics_test.cpp SessionFrames_test.cpp SessionSteps_test.cpp RenderScheduler_test.cpp
    LIBS vicinity_session vicinity_imageio)
endif()

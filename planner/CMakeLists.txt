# nook::planner: photographic objects, extraction, structure lines, strips, safety, ordering,
# transitions, baselines, flight statistics, flight-controller exports (paper section 3).
file(GLOB NOOK_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_PLANNER_SOURCES)
  nook_add_library(planner SOURCES ${NOOK_PLANNER_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS TBB::tbb)
endif()

# nook::evaluation: visibility, per-triangle metrics, coverage reports, plan comparison.
file(GLOB NOOK_EVALUATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_EVALUATION_SOURCES)
  nook_add_library(evaluation SOURCES ${NOOK_EVALUATION_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS TBB::tbb)
endif()

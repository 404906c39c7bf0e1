# nook::refinement: the layer above the planner and the evaluation. Gap filling measures a strip
# plan with the evaluation's coverage rule and adds the shots the strips leave out, so neither
# lower library depends on the other.
file(GLOB NOOK_REFINEMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
nook_add_library(refinement SOURCES ${NOOK_REFINEMENT_SOURCES} PUBLIC_DEPS nook::planner
                 PRIVATE_DEPS nook::evaluation TBB::tbb)

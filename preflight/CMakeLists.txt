# nook::preflight: the independent preflight of a plan (`nook check`): clearance, crossing, inside,
# AGL, altitude, no-fly, gimbal, battery and waypoint limits. Shares no code with the planner's
# safety rules; only core's mesh queries (RayCaster, GroundModel).
file(GLOB NOOK_PREFLIGHT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
nook_add_library(preflight SOURCES ${NOOK_PREFLIGHT_SOURCES} PUBLIC_DEPS nook::core)

# nook::planner: photographic objects, extraction, structure lines, strips, safety, ordering,
# transitions, baselines, flight statistics, flight-controller exports (paper section 3).
# libzip writes the DJI WPML .kmz (exports.cc); pkg-config, because Debian's libzip CMake config
# references the zipcmp tools that libzip-dev does not install.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NOOK_LIBZIP REQUIRED IMPORTED_TARGET libzip)
file(GLOB NOOK_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_PLANNER_SOURCES)
  nook_add_library(planner SOURCES ${NOOK_PLANNER_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS TBB::tbb PkgConfig::NOOK_LIBZIP)
endif()

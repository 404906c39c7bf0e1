# nook::core: frames and poses, cameras, meshes and their I/O, the mission file, georeference,
# ray casting (Embree, private), logging and progress. Depends on no other nook module.
file(GLOB NOOK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
nook_add_library(core
  SOURCES ${NOOK_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS assimp::assimp embree TBB::tbb PROJ::proj Threads::Threads GDAL::GDAL nook_openscenegraph CGAL::CGAL)
target_compile_definitions(nook_core PRIVATE NOOK_VERSION="${PROJECT_VERSION}")
# The readers built on OpenSceneGraph, GDAL and CGAL, and the point-cloud readers, are compiled
# on their own in a unity build (scripts/sanitize.sh): their headers are large and their
# file-local helpers share names with other files'.
set_source_files_properties(osgb.cc dem_terrain.cc las_reader.cc ply_points.cc point_cloud_io.cc
                            surface_reconstruction.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

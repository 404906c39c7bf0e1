# Every third-party library nook uses, found once. All are Debian 12 packages
# (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PROJ REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(exiv2 REQUIRED CONFIG)  # EXIF/XMP of rendered photos
find_package(GDAL REQUIRED)  # GeoTIFF: DEM terrain proxies (core), DOM/facade images (ortho)
# OSGB tile sets (DJI Terra, ContextCapture): OpenSceneGraph reads them with its osgb plugin.
find_package(OpenSceneGraph 3.6 REQUIRED COMPONENTS osgDB)
add_library(nook_openscenegraph INTERFACE)
target_include_directories(nook_openscenegraph SYSTEM INTERFACE ${OPENSCENEGRAPH_INCLUDE_DIRS})
target_link_libraries(nook_openscenegraph INTERFACE ${OPENSCENEGRAPH_LIBRARIES})
# Point cloud -> proxy surface (alpha wrapping, Poisson, advancing front): CGAL 5.5, header-only.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)

# OpenCV: Debian's split packages ship no OpenCVConfig.cmake (only the libopencv-dev meta-package
# does, and it pulls in VTK and Qt), so link the three modules by name.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
endforeach()
add_library(nook_opencv INTERFACE)
target_include_directories(nook_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(nook_opencv INTERFACE ${OPENCV_imgcodecs_LIBRARY} ${OPENCV_imgproc_LIBRARY}
                      ${OPENCV_core_LIBRARY})
add_library(nook::opencv ALIAS nook_opencv)
# SIFT, for the test that checks rendered photos' feature matches against the true geometry.
find_library(OPENCV_features2d_LIBRARY opencv_features2d)

if(NOOK_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# nook::ortho: orthographic DOM and facade images, tiling, dodging, GeoTIFF and world files.
# GDAL stays private (no GDAL type in a public header); OpenCV is public so the tests and the
# benchmark read the PNG/TIFF products back with it.
file(GLOB NOOK_ORTHO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_ORTHO_SOURCES)
  nook_add_library(ortho SOURCES ${NOOK_ORTHO_SOURCES} PUBLIC_DEPS nook::core nook::renderer nook::opencv
                   PRIVATE_DEPS GDAL::GDAL)
endif()

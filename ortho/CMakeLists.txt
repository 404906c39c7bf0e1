# nook::ortho: orthographic DOM and facade images, tiling, dodging, GeoTIFF and world files.
file(GLOB NOOK_ORTHO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_ORTHO_SOURCES)
  nook_add_library(ortho SOURCES ${NOOK_ORTHO_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS nook::opencv)
endif()

# nook::renderer: off-screen GL context backends (OSMesa, EGL) and the GL renderer.
file(GLOB NOOK_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOOK_RENDERER_SOURCES)
  nook_add_library(renderer SOURCES ${NOOK_RENDERER_SOURCES} PUBLIC_DEPS nook::core
                   PRIVATE_DEPS nook::opencv)
endif()

# nook::renderer: off-screen GL context backends (OSMesa, EGL) and the GL 3.3 core renderer.
#
# GL is reached only through a glad2 loader with one function table per context (`--mx`),
# generated at build time from Debian's python3-glad (offline, --reproducible). libEGL and libOSMesa
# are dlopen'ed at run time with RTLD_LOCAL, so neither is linked and their gl* symbols never clash
# (formats.md: linking both and calling gl* directly breaks with NVIDIA's EGL).
find_program(NOOK_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(NOOK_GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${NOOK_GLAD_DIR}/src/gl.c ${NOOK_GLAD_DIR}/include/glad/gl.h
  COMMAND ${NOOK_SYSTEM_PYTHON} -m glad --quiet --reproducible --api gl:core=3.3 --extensions=
          --out-path ${NOOK_GLAD_DIR} c --mx
  COMMENT "Generating the GL 3.3 core loader (glad2 --mx)"
  VERBATIM)
add_library(nook_glad STATIC ${NOOK_GLAD_DIR}/src/gl.c)
target_include_directories(nook_glad PUBLIC ${NOOK_GLAD_DIR}/include)
set_target_properties(nook_glad PROPERTIES C_STANDARD 99)
target_compile_options(nook_glad PRIVATE -w)

file(GLOB NOOK_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
nook_add_library(renderer
  SOURCES ${NOOK_RENDERER_SOURCES}
  PUBLIC_DEPS nook::core
  PRIVATE_DEPS nook_glad nook::opencv TBB::tbb exiv2lib ${CMAKE_DL_LIBS})

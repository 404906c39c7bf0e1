# nook_procedural: the generator of the bundled demo proxies (`nook asset`): mesh building blocks,
# procedural textures (OpenCV only encodes the JPEGs, privately) and one file per asset.
file(GLOB NOOK_PROCEDURAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(nook_procedural STATIC ${NOOK_PROCEDURAL_SOURCES})
target_include_directories(nook_procedural PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nook_procedural PUBLIC nook::core PRIVATE nook::opencv)

# drape_render: draw lists -> sRGB images (OSMesa), PNG (libpng), MP4 (libav). It knows
# nothing of sim/. Never link libGL next to OSMesa (glvnd's libGL takes the gl* symbols
# and rendering silently produces nothing): OSMesa exports the GL entry points itself.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
find_package(PNG REQUIRED)
# stb_image for fabric textures of any common format (Debian compiles stb into libstb)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# the bundled studio environment compiled in (environment = "studio" needs no file)
set(STUDIO_HDR ${PROJECT_SOURCE_DIR}/scenes/environments/studio.hdr)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${STUDIO_HDR})
file(READ ${STUDIO_HDR} STUDIO_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," STUDIO_BYTES "${STUDIO_HEX}")
configure_file(image/studio_environment.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/studio_environment.cpp @ONLY)

add_library(drape_render
  ${CMAKE_CURRENT_BINARY_DIR}/studio_environment.cpp
  gl/osmesa_context.cpp
  gl/renderer.cpp
  image/annotate.cpp
  image/compare.cpp
  image/environment.cpp
  image/weave.cpp
  image/plot.cpp
  image/png.cpp
  scene/draw_list.cpp
  scene/subdivision.cpp
  video/mp4_writer.cpp
)
target_include_directories(drape_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drape_render
  PUBLIC Eigen3::Eigen
  PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV PNG::PNG PkgConfig::STB)

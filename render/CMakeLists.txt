# drape_render: draw lists -> sRGB images (OSMesa), PNG (libpng), MP4 (libav). It knows
# nothing of sim/. Never link libGL next to OSMesa (glvnd's libGL takes the gl* symbols
# and rendering silently produces nothing): OSMesa exports the GL entry points itself.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
find_package(PNG REQUIRED)
# stb_image for fabric textures of any common format (Debian compiles stb into libstb)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(drape_render
  gl/osmesa_context.cpp
  gl/renderer.cpp
  image/annotate.cpp
  image/compare.cpp
  image/environment.cpp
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

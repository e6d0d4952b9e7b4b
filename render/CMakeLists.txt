# drape_render: turns OBJ caches into images (OSMesa, PNG, MP4). It knows nothing of
# sim/. The render stage is the next piece of work, so the library has no sources yet.
add_library(drape_render INTERFACE)

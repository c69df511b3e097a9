# The OpenGL 4.5 core renderer (no widgets), and an OSMesa context for headless use.
add_library(relievo_render STATIC GpuTimer.cpp MeshBuffers.cpp Renderer.cpp RendererProgressive.cpp RendererUploads.cpp ShaderInterface.cpp ShaderLibrary.cpp)
relievo_embed_shaders(relievo_render
  ${PROJECT_SOURCE_DIR}/shaders/common.glsl
  ${PROJECT_SOURCE_DIR}/shaders/mesh.vert
  ${PROJECT_SOURCE_DIR}/shaders/relief_search.glsl
  ${PROJECT_SOURCE_DIR}/shaders/maxmip.glsl
  ${PROJECT_SOURCE_DIR}/shaders/relief.frag
  ${PROJECT_SOURCE_DIR}/shaders/fullscreen.vert
  ${PROJECT_SOURCE_DIR}/shaders/tonemap.frag)
target_link_libraries(relievo_render PUBLIC relievo_core PRIVATE relievo_glad relievo_warnings)

add_library(relievo_headless STATIC HeadlessContext.cpp)
target_link_libraries(relievo_headless PUBLIC relievo_render PRIVATE PkgConfig::OSMESA relievo_warnings)

relievo_add_test(tst_relief_accuracy SOURCES tst_relief_accuracy.cpp LIBS relievo_headless)
set_target_properties(tst_relief_accuracy PROPERTIES AUTOMOC ON)
relievo_add_test(tst_shading SOURCES tst_shading.cpp LIBS relievo_headless)
set_target_properties(tst_shading PROPERTIES AUTOMOC ON)
relievo_add_test(tst_cli_render SOURCES tst_cli_render.cpp LIBS relievo_core Qt6::Core)
set_target_properties(tst_cli_render PROPERTIES AUTOMOC ON)
target_compile_definitions(tst_cli_render PRIVATE RELIEVO_CLI="$<TARGET_FILE:relievo-cli>")
add_dependencies(tst_cli_render relievo-cli)
relievo_add_test(tst_environment SOURCES tst_environment.cpp LIBS relievo_headless)
set_target_properties(tst_environment PROPERTIES AUTOMOC ON)
relievo_add_test(tst_nodata SOURCES tst_nodata.cpp LIBS relievo_headless)
set_target_properties(tst_nodata PROPERTIES AUTOMOC ON)
# The orbit camera's matrices: no GL, only the render library's Camera.
relievo_add_test(tst_camera SOURCES tst_camera.cpp LIBS relievo_render)
set_target_properties(tst_camera PROPERTIES AUTOMOC ON)
relievo_add_test(tst_background SOURCES tst_background.cpp LIBS relievo_headless)
set_target_properties(tst_background PROPERTIES AUTOMOC ON)
relievo_add_test(tst_renderer SOURCES tst_renderer.cpp LIBS relievo_headless relievo_glad)
set_target_properties(tst_renderer PROPERTIES AUTOMOC ON)
# Mipmapped lookups at every scale and adaptive linear steps (ALGORITHMS.md §3.7, §3.10).
relievo_add_test(tst_filtering SOURCES tst_filtering.cpp LIBS relievo_headless)
set_target_properties(tst_filtering PROPERTIES AUTOMOC ON)
# Whole models through the renderer (ALGORITHMS.md §7): plane parity, mirrored uv, seams, holes,
# and curved-model accuracy against the CPU displaced-surface reference.
relievo_add_test(tst_models_render SOURCES tst_models_render.cpp LIBS relievo_headless)
set_target_properties(tst_models_render PROPERTIES AUTOMOC ON)
# Method maxmip on the GL path: exact hits on the demo wall and rough maps, shadows (issue 13).
relievo_add_test(tst_maxmip_render SOURCES tst_maxmip_render.cpp LIBS relievo_headless)
set_target_properties(tst_maxmip_render PROPERTIES AUTOMOC ON)
# Horizon-map shadows against marched ones on the demo wall; the light power cutoff (issue 13).
relievo_add_test(tst_horizon_render SOURCES tst_horizon_render.cpp LIBS relievo_headless)
set_target_properties(tst_horizon_render PROPERTIES AUTOMOC ON)

# The algorithms, free of Qt and GL, one folder per domain (see docs/ARCHITECTURE.md).
add_library(relievo_core STATIC
  image/Albedo.cpp image/AtomicFile.cpp image/ColorMap.cpp image/DepthMap.cpp image/ImageIO.cpp image/NormalMap.cpp image/PngCheck.cpp image/ExrCheck.cpp
  relief/DemoScene.cpp relief/HeightField.cpp relief/HitAccuracy.cpp relief/Method.cpp relief/ReliefInputs.cpp
  relief/ReliefSearch.cpp
  cones/ConeMap.cpp cones/ConeMapFile.cpp
  io/InputFile.cpp io/OutputSet.cpp
  lighting/LightSet.cpp lighting/MedianCut.cpp lighting/Probe.cpp
  project/Parameters.cpp project/Project.cpp
  scene/Scene.cpp)
target_include_directories(relievo_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relievo_core PUBLIC glm::glm PRIVATE TBB::tbb PkgConfig::OIIO nlohmann_json::nlohmann_json relievo_warnings)

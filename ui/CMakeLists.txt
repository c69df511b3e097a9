# The studio's widgets (Qt 6): main window, dock panels (one per file), viewport, and the
# widget-free pipeline (Document, Scheduler, JobManager) that the tests drive without a display.
find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets Concurrent)
add_library(relievo_ui STATIC
  Document.cpp JobManager.cpp Scheduler.cpp Thumbnails.cpp
  MainWindow.cpp Viewport.cpp ParameterControls.cpp FileDropEdit.cpp ProbePreview.cpp
  ModelPanel.cpp ProbePanel.cpp AlgorithmPanel.cpp StepsPanel.cpp JobsPanel.cpp)
set_target_properties(relievo_ui PROPERTIES AUTOMOC ON)
target_link_libraries(relievo_ui PUBLIC relievo_render Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent PRIVATE relievo_warnings)
target_sources(relievo_ui PRIVATE Autosave.cpp)
# Cone-map and job states as text (issue 10); jobs lower their TBB workers (JobManager) and the
# image dialogs list OpenImageIO's extensions (FileDropEdit).
target_sources(relievo_ui PRIVATE StatusText.cpp)
target_link_libraries(relievo_ui PRIVATE TBB::tbb PkgConfig::OIIO)
# The probe editor (issue 12): a separate window over project.probe.build.
target_sources(relievo_ui PRIVATE ProbeEditor.cpp ProbeEditorLayout.cpp ProbeEditorMask.cpp ProbeImageView.cpp)
# The reference render (issue 14): the progressive background job, its panel, the compare view.
target_sources(relievo_ui PRIVATE ReferenceJob.cpp ReferencePanel.cpp CompareView.cpp)

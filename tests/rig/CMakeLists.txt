# The default face rig, the renderer and the glTF export (tools/riggen, tools/render).
if(TARGET myoface_riggen AND TARGET myoface_render AND TARGET myoface_rigc)
  find_package(TinyGLTF REQUIRED)
  myoface_add_test(test_default_rig default_rig_test.cpp
                   LIBS myoface_riggen myoface_render myoface_rigc LABELS unit)
  myoface_add_test(test_renderer renderer_test.cpp LIBS myoface_render myoface_rigc LABELS unit)
  myoface_add_test(test_gltf_export gltf_export_test.cpp
                   LIBS myoface_render myoface_rigc TinyGLTF::TinyGLTF LABELS unit)
endif()
if(TARGET myoface)
  myoface_add_test(test_cli_render cli_render_test.cpp LABELS tools cli)
  target_compile_definitions(test_cli_render PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
  add_dependencies(test_cli_render myoface)
endif()
# Eyes and gaze on rendered faces (renderer + runtime's PupilLocator + the solver's eyes).
if(TARGET myoface_render AND TARGET myoface_default_rig)
  myoface_add_test(test_eye_gaze eye_gaze_test.cpp
                   LIBS myoface_render myoface_default_rig myoface_test_alloc LABELS unit)
endif()

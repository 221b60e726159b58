# The glTF export as avatar tools read it: the Khronos validator and three.js's GLTFLoader
# (npm, pinned by package-lock.json, installed into the build tree) on the file the real
# `myoface export-gltf` writes. Native only (node runs the host's binary).
if(TARGET myoface AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME gltf_validator_three
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_test.sh $<TARGET_FILE:myoface>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/node)
  set_tests_properties(gltf_validator_three PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       LABELS "tools")
endif()

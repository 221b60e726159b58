# myoface_rigc: host-side rig source handling — the rig JSON reader/writer, OBJ mesh I/O,
# the Parke–Waters importer and LoadRigFile (JSON or .myo -> loaded Rig) for the CLI.
# myoface-rigc: a minimal host executable (rig JSON -> .myo) that the build runs to embed
# the default rig (runtime/default_rig); it links no CLI11 so it builds early and fast.
if(TARGET myoface_rigc)
  return()  # already added (runtime/default_rig adds this folder when tools are off)
endif()
find_package(nlohmann_json 3.9 REQUIRED)
find_package(tinyobjloader REQUIRED)

add_library(myoface_rigc STATIC
  src/obj_mesh.cpp
  src/rig_json_reader.cpp
  src/rig_json_writer.cpp
  src/rig_file.cpp
  src/waters_import.cpp
)
target_include_directories(myoface_rigc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myoface_rigc
  PUBLIC myoface_rig_host
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader myoface_warnings)

add_executable(myoface-rigc rigc_main.cpp)
target_link_libraries(myoface-rigc PRIVATE myoface_rigc myoface_warnings)

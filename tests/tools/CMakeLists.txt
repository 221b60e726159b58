# Tests of the host tools: rig JSON loader/writer, Parke–Waters importer and conformance,
# compiled round trip, the embedded default rig and the `myoface` subcommands.
if(NOT TARGET myoface_rigc)
  return()
endif()
find_package(nlohmann_json 3.9 REQUIRED)

myoface_add_test(test_rig_json rig_json_test.cpp
  LIBS myoface_rigc nlohmann_json::nlohmann_json LABELS unit tools)
myoface_add_test(test_waters_import waters_import_test.cpp
  LIBS myoface_rigc LABELS unit tools waters)
myoface_add_test(test_waters_conformance waters_conformance_test.cpp
  LIBS myoface_rigc LABELS tools waters conformance)

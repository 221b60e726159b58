# myoface_riggen: the procedural generator of the default face rig (models/default).
add_library(myoface_riggen STATIC
  src/default_face.cpp
  src/face_shape.cpp
)
target_include_directories(myoface_riggen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(myoface_riggen PUBLIC myoface_rig_host PRIVATE myoface_rigc myoface_warnings)

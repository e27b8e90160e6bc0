# Tests of the machine module: mesh import and mass properties, kinematic and dynamic bodies,
# the G13 pendulum (docs/verification.md), and the mesh assets in meshes/.
agridem_add_test(machine_mesh_import_test
  SOURCES mesh_import_test.cpp
  LIBS agridem::machine)
agridem_add_test(machine_test
  SOURCES machine_test.cpp
  LIBS agridem::machine)
agridem_add_test(machine_pendulum_test
  SOURCES pendulum_test.cpp
  LIBS agridem::machine)
agridem_add_test(machine_meshes_test
  SOURCES meshes_test.cpp
  LIBS agridem::machine)
agridem_add_test(machine_mesh_assembly_test
  SOURCES mesh_assembly_test.cpp
  LIBS agridem::machine)
agridem_add_test(machine_checkpoint_test
  SOURCES machine_checkpoint_test.cpp
  LIBS agridem::machine)

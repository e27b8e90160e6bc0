# Tests of the coupling module: the wall binding (mesh in the body frame, rigid motion between
# machine steps), the co-simulation against closed forms (kinematic plate reaction, flywheel
# impact, free plate momentum) and the energy ledger.
agridem_add_test(coupling_wall_binding_test
  SOURCES wall_binding_test.cpp
  LIBS agridem::coupling)
agridem_add_test(coupling_simulation_test
  SOURCES simulation_test.cpp
  LIBS agridem::coupling)
agridem_add_test(coupling_energy_ledger_test
  SOURCES energy_ledger_test.cpp
  LIBS agridem::coupling)
agridem_add_test(coupling_simulation_checkpoint_test
  SOURCES simulation_checkpoint_test.cpp
  LIBS agridem::coupling)
agridem_add_test(coupling_restitution_test
  SOURCES restitution_test.cpp
  LIBS agridem::coupling)
agridem_add_test(coupling_energy_books_test
  SOURCES energy_books_test.cpp
  LIBS agridem::coupling)

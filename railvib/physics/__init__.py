"""The physics layer: a module per physical part of the paper (track, support, vehicle,
vehicle-track interaction, axle pulses, irregularities, measured excitation, bands, the train's
passage, soil/). Imports only railvib.base."""

"""A pythonfmu3 slave with nothing but one output (no numpy, no scipy, no railvib).

Built twice by tests/test_pythonfmu_exit.py: the guarded build calls
``railvib_fmu_host.finalise_before_unloading`` in its constructor, the unguarded one does not.
"""

from pythonfmu3 import Float64, Fmi3Causality, Fmi3Slave, Fmi3Variability

try:  # bundled beside this script in the guarded build only
    from railvib_fmu_host import finalise_before_unloading
except ImportError:
    finalise_before_unloading = None


class Tiny(Fmi3Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if finalise_before_unloading is not None:
            finalise_before_unloading(self.resources, "Tiny", "x86_64-linux")
        self.time = 0.0
        self.y = 0.0
        self.register_variable(
            Float64(
                "time", causality=Fmi3Causality.independent, variability=Fmi3Variability.continuous
            )
        )
        self.register_variable(Float64("y", causality=Fmi3Causality.output))

    def do_step(self, current_time, step_size):
        self.y = current_time + step_size
        return True

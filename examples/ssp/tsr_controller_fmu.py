"""The tip-speed-ratio law of examples/tsr_law.py as a Co-Simulation FMU, for the SSP of
examples/ssp/build_ssp.py. pythonfmu packs this class and tsr_law.py with its prebuilt FMI
wrapper, which runs them in the Python interpreter of the process that loads the FMU, so the law
is the very code of the FMPy master loop. That process must be a Python one (FMPy, libcosimpy);
another host would have to preload libpython (pythonfmu's README).

Inputs: the turbine's rotor speeds and hub flow speeds; parameter: the commanded ratio; outputs:
the two generator torques, each step's from the inputs the step was given.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from tsr_law import PEAK_RATIO, TipSpeedRatioLaw

ROTORS = (1, 2)


class TsrController(Fmi2Slave):
    description = "Generator torques holding both rotors of DualRotorOCT at a commanded tip-speed ratio"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.tip_speed_ratio = PEAK_RATIO
        self.register_variable(
            Real(
                "tip_speed_ratio",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Commanded tip-speed ratio of both rotors: rotor speed x tip radius / hub flow speed",
            )
        )
        for i in ROTORS:
            for name, description in (
                (f"rotor_speed_{i}", f"Spin rate of rotor {i} [rad/s]: the turbine's rotor_speed_{i}"),
                (f"hub_flow_speed_{i}", f"Current speed at hub {i} [m/s]: the turbine's hub_flow_speed_{i}"),
            ):
                setattr(self, name, 0.0)
                self.register_variable(Real(name, causality=Fmi2Causality.input, description=description))
            # Calculated outputs, which pythonfmu 0.7.0 leaves out of ModelStructure/InitialUnknowns
            # (`fmpy validate` says so); neither FMPy nor libcosim needs that list.
            setattr(self, f"generator_torque_{i}", 0.0)
            self.register_variable(
                Real(
                    f"generator_torque_{i}",
                    causality=Fmi2Causality.output,
                    description=f"Torque of generator {i} [N m], positive braking: the turbine's generator_torque_{i}",
                )
            )
        self.laws = []

    def exit_initialization_mode(self):
        # The ratio is fixed from here on; an importer that passed the turbine's start outputs in
        # initialization mode (libcosim does, FMPy's SSP runner does not) gets a torque at once.
        self.laws = [TipSpeedRatioLaw(self.tip_speed_ratio) for _ in ROTORS]
        self.sample(0.0)

    def do_step(self, current_time, step_size):
        self.sample(step_size)
        return True

    def sample(self, step):
        for i, law in zip(ROTORS, self.laws):
            torque = law.torque(getattr(self, f"rotor_speed_{i}"), getattr(self, f"hub_flow_speed_{i}"), step)
            setattr(self, f"generator_torque_{i}", torque)

"""Instantiate the FMU from two extraction folders, step, free, delete; then exit normally.

The FMU may be an FMI 2.0 (fmpy's FMU2Slave) or an FMI 3.0 one (FMU3Slave).
"""

import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

fmu = sys.argv[1]
description = read_model_description(fmu)
fmi3 = description.fmiVersion.startswith("3")
for index in range(2):
    folder = extract(fmu)
    slave = (FMU3Slave if fmi3 else FMU2Slave)(
        guid=description.guid,
        unzipDirectory=folder,
        modelIdentifier=description.coSimulation.modelIdentifier,
        instanceName=f"tiny{index}",
    )
    slave.instantiate()
    if fmi3:
        slave.enterInitializationMode(startTime=0.0)
    else:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    slave.terminate()
    slave.freeInstance()
    shutil.rmtree(folder, ignore_errors=True)
print("done", flush=True)

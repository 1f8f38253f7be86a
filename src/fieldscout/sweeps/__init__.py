"""Parameter sweeps on Dask: a scenario plus axes, run as whole `simulate_batch` tasks, one
Parquet dataset out.

```python
import fieldscout

report = fieldscout.sweep("study.toml", out="study/")   # a LocalCluster of the machine's cores
data = fieldscout.load_sweep("study/")                   # .robots (DataFrame), .info, .samples()
```

The file format is in docs/sweeps.md; `load` checks a file without running it.
"""

from ._task import sensor_seed
from .dataset import SweepData, load_sweep
from .runner import SweepReport, sweep
from .spec import AXIS_KEYS, Sweep, SweepTable, Task, load, loads
from .summary import axis_summary, plot_sweep

__all__ = [
    "sweep",
    "load",
    "loads",
    "load_sweep",
    "Sweep",
    "SweepTable",
    "SweepData",
    "SweepReport",
    "Task",
    "AXIS_KEYS",
    "sensor_seed",
    "axis_summary",
    "plot_sweep",
]

"""emacorr.operating: operating-vibration measurements -- run data in, spectra and order tracks,
predicted-vs-measured comparison (docs/operating.md).

Modules (one job each):

* ``run`` -- the value types: :class:`OperatingRecord` (signals at one speed, with the shaft
  angle) and :class:`OperatingRun` (the records of one test, sorted by speed);
* ``readers`` -- UFF 58 / HDF5 / CSV time histories with the speed per record, per file or from a
  tachometer (:func:`read_run`); ``files`` -- the HDF5 run layout written (simulator time output,
  bundled virtual measurement);
* ``tacho`` -- pulse times, shaft angle and speed from a pulse train; run-ups into speed bins;
* ``spectra`` -- averaged amplitude spectra (window-corrected, 0-pk and RMS) and the waterfall;
* ``orders`` -- computed order tracking (resampling to the shaft angle);
* ``predicted`` -- the simulator's output folder (``emacorr simulate --out DIR``) as order tracks;
* ``compare`` -- measured against predicted: ratios, dB, peak speeds, the paper's sentences;
* ``plots`` -- order amplitude against speed, spectrum overlays, the colour map.

Quick start::

    from emacorr.operating import read_run, order_track
    run = read_run("measurements/data/operating_asbuilt.h5")   # speed from the tachometer channel
    tr = order_track(run, [28, 56, 84])
    tr.of(28)          # (n_speeds, n_sensors) 0-pk m/s^2 at the mesh order
"""

from .orders import OrderTrack, order_track, parse_orders
from .readers import read_run
from .run import OperatingRecord, OperatingRun
from .spectra import averaged_spectrum, waterfall
from .tacho import pulse_times, record_from_tacho, split_speed_bins

__all__ = [
    "OperatingRecord",
    "OperatingRun",
    "OrderTrack",
    "averaged_spectrum",
    "order_track",
    "parse_orders",
    "pulse_times",
    "read_run",
    "record_from_tacho",
    "split_speed_bins",
    "waterfall",
]

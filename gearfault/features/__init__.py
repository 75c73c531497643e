"""Features from simulated or measured signals: spectra, synchronous averages, indicators.

Every function takes plain arrays — samples [any unit], a sampling rate ``fs`` [Hz], a shaft
frequency [Hz] (revolutions per second) or a period [samples] — so a simulated response and a
measured recording go through the same code.

- :mod:`~gearfault.features.signals`: read CSV / WAV / NPY / NPZ / MAT recordings (in chunks);
- :mod:`~gearfault.features.speed`: revolution marks from a speed, a tachometer or the signal;
  :mod:`~gearfault.features.order_tracking`: from the phase of a mesh harmonic (tacholess
  order tracking of a drifting speed);
- :mod:`~gearfault.features.spectrum`: amplitude spectrum, Welch PSD, order spectra;
- :mod:`~gearfault.features.tsa`: time-synchronous average; regular, residual, difference;
- :mod:`~gearfault.features.indicators`: RMS, kurtosis, crest factor, FM0, FM4, NA4, NB4,
  M6A, M8A, energy ratio; :mod:`~gearfault.features.sidebands`: SLF, SI, SER, line amplitudes;
- :mod:`~gearfault.features.sections`: Poincaré-section features (DBSCAN clusters, noise,
  spread, recurrence per revolution);
- :mod:`~gearfault.features.pipeline`: all of it per window of N revolutions;
  :mod:`~gearfault.features.response`: the same for a simulated ``Response``.
"""

from gearfault.features.indicators import (
    INDICATOR_NAMES,
    condition_indicators,
    crest_factor,
    energy_ratio,
    fm0,
    fm4,
    kurtosis,
    m6a,
    m8a,
    na4,
    nb4,
    rms,
)
from gearfault.features.order_tracking import marks_from_mesh_phase, mesh_phase_angle
from gearfault.features.pipeline import RevolutionSource, file_window_features, window_features
from gearfault.features.response import response_signal, response_window_features
from gearfault.features.sections import SectionFeatures, section_features
from gearfault.features.sidebands import (
    sideband_amplitudes,
    sideband_energy_ratio,
    sideband_index,
    sideband_level_factor,
    spectral_line_amplitudes,
)
from gearfault.features.signals import Recording, read_recording, recording_from_array
from gearfault.features.spectrum import (
    amplitude_spectrum,
    order_spectrum,
    tsa_order_spectrum,
    welch_psd,
)
from gearfault.features.speed import (
    RevolutionMarks,
    estimate_period,
    marks_from_period,
    marks_from_speed,
    marks_from_tachometer,
    revolution_period,
)
from gearfault.features.tsa import (
    SynchronousAverage,
    difference_signal,
    regular_signal,
    residual_signal,
    time_synchronous_average,
)

__all__ = [
    "INDICATOR_NAMES",
    "Recording",
    "RevolutionMarks",
    "RevolutionSource",
    "SectionFeatures",
    "SynchronousAverage",
    "amplitude_spectrum",
    "condition_indicators",
    "crest_factor",
    "difference_signal",
    "energy_ratio",
    "estimate_period",
    "file_window_features",
    "fm0",
    "fm4",
    "kurtosis",
    "m6a",
    "m8a",
    "marks_from_mesh_phase",
    "marks_from_period",
    "marks_from_speed",
    "marks_from_tachometer",
    "mesh_phase_angle",
    "na4",
    "nb4",
    "order_spectrum",
    "read_recording",
    "recording_from_array",
    "regular_signal",
    "residual_signal",
    "response_signal",
    "response_window_features",
    "revolution_period",
    "rms",
    "section_features",
    "sideband_amplitudes",
    "sideband_energy_ratio",
    "sideband_index",
    "sideband_level_factor",
    "spectral_line_amplitudes",
    "time_synchronous_average",
    "tsa_order_spectrum",
    "welch_psd",
    "window_features",
]

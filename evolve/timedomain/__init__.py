"""Time-domain vehicle-track model: modal Timoshenko rail on discrete sleepers, moving wheel
masses, nonlinear Hertz contact.

Modules: :mod:`.modal` (rail modes, residual flexibility), :mod:`.model` (assembled track in
its complex eigenbasis, :class:`TrackModel`), :mod:`.integrate` (numba time loop),
:mod:`.checks` (start-up checks), :mod:`.passage` (the API), :mod:`.settle` (the settled
run-in), :mod:`.continuous` (one vehicle running on over a periodic section) and
:mod:`.shift` (the model window moved with it by whole spans).
"""

from .continuous import ContinuousRun
from .model import TrackModel
from .passage import PassageResult, Profile, simulate_fixed, simulate_passage, track_model

__all__ = ["ContinuousRun", "TrackModel", "PassageResult", "Profile", "simulate_fixed",
           "simulate_passage", "track_model"]

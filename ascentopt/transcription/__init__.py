"""Direct-collocation transcriptions: strategy objects that turn one phase's ODE into NLP defects.

:data:`TRANSCRIPTIONS` maps each name a mission file or the CLI may give to its class; every class
obeys the contract of :class:`ascentopt.transcription.base.Transcription`. A new transcription is
one subclass and one entry here.
"""

from .base import Mesh, Transcription
from .hermite_simpson import HermiteSimpson
from .radau import LegendreGaussRadau

#: name (``[solver] transcription``, ``--transcription``) -> transcription class
TRANSCRIPTIONS: dict[str, type[Transcription]] = {
    HermiteSimpson.name: HermiteSimpson,
    LegendreGaussRadau.name: LegendreGaussRadau,
}


def make_transcription(name: str, degree: int = 3) -> Transcription:
    """The transcription called ``name``; ``degree`` is used by those that have one (Radau)."""
    try:
        cls = TRANSCRIPTIONS[name]
    except KeyError:
        listed = ", ".join(f'"{n}"' for n in TRANSCRIPTIONS)
        raise ValueError(f'transcription "{name}" is not one of {listed}') from None
    return cls.from_settings(degree)


__all__ = ["Mesh", "Transcription", "HermiteSimpson", "LegendreGaussRadau", "TRANSCRIPTIONS",
           "make_transcription"]

"""Typed exception hierarchy.

Every error the library raises on purpose derives from :class:`AllAttitudeError`.
Errors caused by the caller's input also derive from :class:`ValueError`, so
generic ``except ValueError`` code keeps working.  The CLI turns any
``AllAttitudeError`` into one line on stderr and exit status 2.
"""

from __future__ import annotations

__all__ = [
    "AllAttitudeError",
    "InputError",
    "NonFiniteError",
    "ShapeError",
    "NotUnitQuaternionError",
    "NotRotationMatrixError",
    "UnknownNameError",
    "UnsupportedCombinationError",
    "ConfigError",
    "SingularityError",
    "EnvelopeError",
    "StepSizeError",
    "WorkLimitError",
    "IntegrationError",
    "CompileError",
    "ReportError",
    "AllAttitudeWarning",
    "IgnoredOptionWarning",
    "ConstraintStabilityWarning",
]


class AllAttitudeError(Exception):
    """Root of every error raised deliberately by allattitude."""


class InputError(AllAttitudeError, ValueError):
    """The caller passed something the library cannot accept."""


class NonFiniteError(InputError):
    """An input (or a user callback's output) contains NaN or infinity."""


class ShapeError(InputError):
    """An array argument has the wrong shape."""


class NotUnitQuaternionError(InputError):
    """A quaternion is zero, or not of unit norm where unit norm is required."""


class NotRotationMatrixError(InputError):
    """A matrix is not a proper rotation (orthogonal with determinant +1)."""


class UnknownNameError(InputError):
    """A method, integrator, profile, maneuver or formulation name is unknown."""


class UnsupportedCombinationError(UnknownNameError):
    """A valid integrator name that the chosen method cannot use (geometric ⇒ quaternion only)."""


class ConfigError(InputError):
    """A configuration or scenario file is malformed (names the file and key)."""


class SingularityError(InputError):
    """A formulation was asked to start at (or too near) one of its singular points."""


class EnvelopeError(InputError):
    """A force evaluation left the range of an aircraft's tables (``beyond_table="raise"``)."""


class StepSizeError(InputError):
    """A step size or duration is non-positive, non-finite or inconsistent."""


class WorkLimitError(StepSizeError):
    """A run would take more steps, or its output more memory, than the limit allows.

    Raised before any work starts; the message says how many steps (or bytes) the run
    would need, the limit in force and how to raise it (the ``max_steps`` keyword, or the
    environment variables ``ALLATTITUDE_MAX_STEPS`` / ``ALLATTITUDE_MAX_OUTPUT_BYTES``; see
    :func:`allattitude._validate.check_work`).
    """


class IntegrationError(AllAttitudeError):
    """A computation failed at run time (for example the state became non-finite)."""


class CompileError(AllAttitudeError):
    """The C compiler is missing or failed on the generated NLP code."""


class ReportError(AllAttitudeError):
    """One or more report parts failed."""


class AllAttitudeWarning(UserWarning):
    """Root of every warning issued deliberately by allattitude."""


class IgnoredOptionWarning(AllAttitudeWarning):
    """An option was given that has no effect with the chosen method or integrator.

    The run goes on without it; the result's ``.options`` records what was used (and, under
    ``"ignored"``, what was not).
    """


class ConstraintStabilityWarning(AllAttitudeWarning, RuntimeWarning):
    """k·h is allowed by the study's bound but this integrator does not damp the norm error."""

"""Simulation internals: trajectory type, events, recorder, drivers (the API is :mod:`allattitude.flight.simulate`)."""

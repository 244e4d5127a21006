"""Spline families behind one `Curve` interface (filled in by the curves work)."""

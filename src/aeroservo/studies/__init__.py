"""Workflows over an aircraft: flutter study, trim, maneuver scenarios, case runs, the demo."""

"""The demo study and its self-contained HTML report (``aeroservo demo``)."""

from aeroservo.report.demo import STAGES, DemoResult, run_demo, summary_lines
from aeroservo.report.html import SECTIONS, render_report

__all__ = ["SECTIONS", "STAGES", "DemoResult", "render_report", "run_demo", "summary_lines"]

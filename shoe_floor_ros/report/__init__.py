"""Offline analysis report: figures (matplotlib, Agg) and a self-contained HTML page."""

"""Benchmark scenes: scanray scene files and their POV-Ray 3.7 twins (see make.py)."""

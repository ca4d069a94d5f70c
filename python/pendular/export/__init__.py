"""Exporters of pendular's results to other codes' formats (``yade_tables``: YADE's capillary files)."""

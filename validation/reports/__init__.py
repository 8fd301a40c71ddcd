"""validation.reports: the files people read.

The estimator, encounter and evaluation reports (``<name>_plots``, ``write_<name>_report``),
tracks as a table and a picture, and the HTML pieces they share.
"""

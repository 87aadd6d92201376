"""Report generation: figures and the HTML report assembled from the studies.

The report imports the library, never the reverse.
"""

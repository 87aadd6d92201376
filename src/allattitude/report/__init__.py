"""Report generation: figures and the HTML report assembled from the studies.

The report imports the library, never the reverse.  :mod:`.build` runs the report's parts
(:mod:`.parts`) and writes its page (:mod:`.page`); the figures are drawn by the ``*_figures``
modules and the 3-D views by :mod:`.viewer`.
"""

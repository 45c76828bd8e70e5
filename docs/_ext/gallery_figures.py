"""A sphinx-gallery image scraper for the figures of :mod:`tdsuspension.plotting`."""

import weakref


class ProjectFigureScraper:
    """Put in the page every figure that a tutorial's step made with tdsuspension.plotting.

    The project's plots are pyplot-free ``Figure`` objects, which sphinx-gallery's own
    matplotlib scraper (pyplot's figure list) does not see; a tutorial keeps the figure it
    draws (``fig, axes = plot_...``), and this finds it among the script's globals.
    """

    def __init__(self):
        self._saved = weakref.WeakSet()

    def __reduce__(self):
        # Sphinx pickles its configuration: the figures seen are not part of it
        return (ProjectFigureScraper, ())

    def __repr__(self):
        # a stable description, so that Sphinx can tell whether the configuration changed
        return "ProjectFigureScraper()"

    def __call__(self, block, block_vars, gallery_conf, **kwargs):
        from matplotlib.figure import Figure
        from sphinx_gallery.scrapers import figure_rst

        found = []
        for value in block_vars["example_globals"].values():
            for item in value if isinstance(value, (tuple, list)) else (value,):
                # pyplot's figures (they have a number) are the matplotlib scraper's
                if (isinstance(item, Figure) and not hasattr(item, "number")
                        and item not in self._saved and item not in found):
                    found.append(item)
        paths = []
        for figure, path in zip(found, block_vars["image_path_iterator"]):
            figure.savefig(path, dpi=110)
            self._saved.add(figure)
            paths.append(path)
        return figure_rst(paths, gallery_conf["src_dir"])

"""The web playground: ``subdiv serve`` and its small JSON API.

A thin layer over the library.  :mod:`.api` checks requests and calls the
public API (:func:`subdiv.scheme`, :meth:`subdiv.Scheme.refine`,
:func:`subdiv.analyze`); :mod:`.server` is the standard-library HTTP server;
``static/`` holds the single page (``index.html``, ``app.js``,
``style.css``).  Nothing here computes analysis of its own.  The API is
documented in ``docs/web.md``.
"""

from .server import DEFAULT_HOST, DEFAULT_PORT, make_server, serve, start_in_thread

__all__ = ["make_server", "serve", "start_in_thread", "DEFAULT_HOST", "DEFAULT_PORT"]

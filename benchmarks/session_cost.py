"""What the server does for a new session but the websocket, in this process (``bench_speedups.py``).

The app's page built into a new document (Panel registering its callbacks), Bokeh's
validation when its setting is on (as ``Application.initialize_document``), the page's
resource bundle (``panel.io.server.bundle_resources``, as Panel's page rendering looks it
up) and the document serialized into the PULL-DOC reply.  Imports nothing of the
dashboard: an older checkout's app can be measured with it too.
"""

from __future__ import annotations

import time
from typing import Callable

import panel.io.server as panel_server
from bokeh.document import Document
from bokeh.protocol import Protocol
from bokeh.resources import Resources
from bokeh.settings import settings as bokeh_settings
from panel.io.state import set_curdoc

__all__ = ["PROTOCOL", "RESOURCES", "build_and_send"]

PROTOCOL = Protocol()
RESOURCES = Resources(mode="server", root_url="/")


def build_and_send(create_app: Callable) -> tuple[float, Document, object]:
    """CPU seconds of one session's page built and sent, its document and its page (to measure more, or drop)."""
    doc = Document()
    t0 = time.process_time()
    with set_curdoc(doc):
        page = create_app()
        with doc.models.freeze():
            page.server_doc(doc)
        if bokeh_settings.perform_document_validation():
            doc.validate()
        panel_server.bundle_resources(doc.roots, RESOURCES)
        reply = PROTOCOL.create("PULL-DOC-REPLY", "request", doc)
        _ = reply.header_json, reply.metadata_json, reply.content_json
    return time.process_time() - t0, doc, page

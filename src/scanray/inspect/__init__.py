"""Looking inside a render: heat maps of where the work goes, both pipelines compared,
scene and accelerator facts (``info``), and the text / SVG writers of ``explain``
(docs/inspect.md)."""

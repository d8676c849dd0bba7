"""The report document renders the same content to Markdown and self-contained HTML."""

import base64

from airsusp.report.document import (
    Bullets,
    Document,
    Figure,
    Heading,
    Paragraph,
    Quote,
    Table,
    render_html,
    render_markdown,
)

PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16


def sample():
    document = Document("Title")
    document.add(Heading("Section"),
                 Paragraph("Verdict: **contradicted**, see `H` in *the paper*; 2*3*4."),
                 Quote("the smaller the diameter <more> & more"),
                 Bullets(("one", "two")), Table(("a", "b|c"), (("1", "x|y"),)),
                 Figure("fig.png", "A figure", PNG))
    return document


def test_markdown_links_figures_and_escapes_table_pipes():
    text = render_markdown(sample())
    assert text.startswith("# Title\n")
    assert "![fig](fig.png)" in text and "*A figure*" in text
    assert "| a | b\\|c |" in text and "| 1 | x\\|y |" in text
    assert "> the smaller the diameter <more> & more" in text
    assert "- one\n- two" in text


def test_html_is_self_contained_and_escaped():
    text = render_html(sample())
    encoded = base64.b64encode(PNG).decode("ascii")
    assert f'src="data:image/png;base64,{encoded}"' in text
    assert "&lt;more&gt; &amp; more" in text
    assert '<strong class="bad">contradicted</strong>' in text and "<code>H</code>" in text
    assert "<em>the paper</em>; 2*3*4." in text
    assert "<link" not in text and "src=\"http" not in text     # nothing external


def test_links_to_anchored_headings_and_preformatted_lines():
    from airsusp.report.document import Preformatted

    document = Document("T")
    document.add(Table(("claim",), (("[R4a](#claim-r4a)",),)),
                 Heading("R4a: stiffness", 4, anchor="claim-r4a"),
                 Preformatted(("[1.2]  M z'' = -k (z - z0) < 0",)))
    html = render_html(document)
    assert '<td><a href="#claim-r4a">R4a</a></td>' in html
    assert '<h4 id="claim-r4a">R4a: stiffness</h4>' in html
    assert "<pre>[1.2]  M z'' = -k (z - z0) &lt; 0</pre>" in html
    markdown = render_markdown(document)
    assert '<a id="claim-r4a"></a>\n\n#### R4a: stiffness' in markdown
    assert "```\n[1.2]  M z'' = -k (z - z0) < 0\n```" in markdown

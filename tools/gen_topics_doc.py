"""Write the topic table of docs/topics.md from shoe_floor_ros.topics (the contract in code).

Run ``python tools/gen_topics_doc.py`` after changing the contract; a test fails when the doc
and the code disagree.
"""

from __future__ import annotations

import sys
from pathlib import Path

from shoe_floor_ros.topics import TOPICS

DOC = Path(__file__).resolve().parents[1] / "docs" / "topics.md"
BEGIN, END = "<!-- topics:begin -->", "<!-- topics:end -->"
QOS_TEXT = {"sensor": "SensorDataQoS policies (best effort, volatile), depth 100",
            "image": "SensorDataQoS policies (best effort, volatile), depth 30",
            "reliable": "reliable, volatile, depth 100",
            "alert": "reliable, transient local, depth 1000",
            "latched": "reliable, transient local, depth 1"}


def table() -> str:
    rows = ["| topic | type | QoS | frame | unit | publisher | what |",
            "|---|---|---|---|---|---|---|"]
    for t in TOPICS:
        name = t.name if t.name.startswith("/") else f"/<foot>/{t.name}"
        rows.append(f"| `{name}` | `{t.msgtype}` | {QOS_TEXT[t.qos]} | `{t.frame}` | {t.unit} "
                    f"| {t.publisher} | {t.description} |")
    return "\n".join(rows)


def render(text: str) -> str:
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{table()}\n{END}{tail}"


if __name__ == "__main__":
    new = render(DOC.read_text())
    if "--check" in sys.argv:
        sys.exit(0 if new == DOC.read_text() else 1)
    DOC.write_text(new)

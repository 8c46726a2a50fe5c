"""Documentation that cannot drift from the code: every installed header is listed in the API
reference, one line each."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_public_header_is_listed_once():
    page = (ROOT / "docs" / "api" / "mainpage.md").read_text()
    headers = sorted(p.relative_to(ROOT / "include").as_posix() for p in (ROOT / "include").rglob("*.hpp"))
    assert headers
    missing = [h for h in headers if page.count("`%s`" % h) != 1]
    assert not missing, "docs/api/mainpage.md must list each once: %s" % missing

#!/usr/bin/env python3
"""Fail on a broken internal link in a built mdBook.

Usage: check-book-links.py BOOK_DIR [MARKDOWN_FILE...]

Every relative `href` and `src` in every HTML page under BOOK_DIR must name a file that
exists (a directory counts through its index.html), and every `#fragment` must be an `id`
(or an `<a name>`) in the page it points to. Links with a scheme (https:, mailto:, ...) are
outside the book and not checked. mdBook rewrites a chapter's `.md` links to `.html`, so a
link to a chapter that does not exist shows up here as a missing file, and one that leaves
the book (a repository file such as ../../ARCHITECTURE.md) as a link outside it: the
published book has nothing beside it.

The Markdown files named after BOOK_DIR (the README and other repository pages that link
into the book's source) are checked too: each relative link must name an existing file, and
a `#fragment` on a link to a chapter (`docs/src/NAME.md`) must be an id in that chapter's
built page.

`print.html` (every chapter on one page) is skipped: mdBook rewrites its links itself, and
each of them is already checked in the chapter it comes from.
"""

import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class Page(HTMLParser):
    """The ids a page defines and the links it makes, with their line numbers."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids = set()
        self.links = []
        self.base = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "base" and attrs.get("href") is not None:
            self.base = attrs["href"]
            return
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("name"):
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            if attrs.get(key) is not None:
                self.links.append((self.getpos()[0], attrs[key]))


def parse(path, cache):
    if path not in cache:
        page = Page()
        page.feed(path.read_text(encoding="utf-8"))
        cache[path] = page
    return cache[path]


def resolve(book, page_path, page, path):
    """The file a link's path names, as a browser resolves it with the book served at the
    site's root (where mdBook's `site-url`, and so 404.html's `<base href="/">`, put it)."""
    if page.base is not None and not path.startswith("/"):
        path = page.base.rstrip("/") + "/" + path
    if path.startswith("/"):
        return (book / path.lstrip("/")).resolve()
    return (page_path.parent / path).resolve()


def broken_links(book):
    cache = {}
    broken = []
    for page_path in sorted(book.rglob("*.html")):
        if page_path.name == "print.html":
            continue
        page = parse(page_path, cache)
        for line, link in page.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith("//"):
                continue
            target = page_path
            if parts.path:
                target = resolve(book, page_path, page, unquote(parts.path))
                if target != book and book not in target.parents:
                    broken.append(f"{page_path.relative_to(book)}:{line}: {link}: outside the book")
                    continue
                if target.is_dir():
                    target = target / "index.html"
                if not target.is_file():
                    broken.append(f"{page_path.relative_to(book)}:{line}: {link}: no such file")
                    continue
            fragment = unquote(parts.fragment)
            if fragment and target.suffix == ".html":
                if fragment not in parse(target, cache).ids:
                    broken.append(
                        f"{page_path.relative_to(book)}:{line}: {link}: "
                        f"no id {fragment!r} in {target.name}"
                    )
    return broken


MARKDOWN_LINK = re.compile(r"\]\(([^)\s]+)\)")


def broken_markdown_links(book, markdown):
    """Broken relative links of a Markdown file outside the book (see the module doc)."""
    cache = {}
    source = (book.parent / "src").resolve()
    broken = []
    for number, text in enumerate(markdown.read_text(encoding="utf-8").splitlines(), 1):
        for link in MARKDOWN_LINK.findall(text):
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or not parts.path:
                continue
            target = (markdown.parent / unquote(parts.path)).resolve()
            if not target.exists():
                broken.append(f"{markdown}:{number}: {link}: no such file")
            elif parts.fragment and target.suffix == ".md" and source in target.parents:
                page = book / target.relative_to(source).with_suffix(".html")
                if unquote(parts.fragment) not in parse(page, cache).ids:
                    broken.append(f"{markdown}:{number}: {link}: no id {parts.fragment!r}")
    return broken


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    book = Path(sys.argv[1]).resolve()
    pages = list(book.rglob("*.html"))
    if not pages:
        sys.exit(f"{book}: no HTML pages (was the book built?)")
    broken = broken_links(book)
    for markdown in sys.argv[2:]:
        broken += broken_markdown_links(book, Path(markdown))
    for message in broken:
        print(message, file=sys.stderr)
    if broken:
        sys.exit(f"{len(broken)} broken internal link(s) in {book}")
    print(f"{len(pages)} pages and {len(sys.argv) - 2} Markdown files: every internal link resolves")


if __name__ == "__main__":
    main()

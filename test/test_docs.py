"""Every relative link and image in the README and in docs/ resolves, anchors included."""

import re

from conftest import REPOSITORY
import pytest

PAGES = [REPOSITORY / 'README.md', *sorted((REPOSITORY / 'docs').glob('*.md'))]
#: [text](target) and ![alt](target), the target in <> where it has spaces, an optional "title".
LINK = re.compile(r'!?\[[^\]]*\]\(\s*(?:<([^>]+)>|([^)\s]+))(?:\s+"[^"]*")?\s*\)')
FENCE = re.compile(r'^```.*?^```', re.DOTALL | re.MULTILINE)
INLINE_CODE = re.compile(r'`[^`\n]*`')


def prose(text):
    """Return ``text`` without code blocks and inline code, where links are not links."""
    return INLINE_CODE.sub('', FENCE.sub('', text))


def anchors(text):
    """Return the anchors GitHub gives the headings of ``text``, duplicates numbered."""
    found, seen = set(), {}
    for heading in re.findall(r'^#{1,6}\s+(.+?)\s*#*\s*$', FENCE.sub('', text), re.MULTILINE):
        slug = re.sub(r'[^\w\- ]', '', heading.lower()).replace(' ', '-')
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        found.add(slug if count == 0 else f'{slug}-{count}')
    return found


def link_targets(text):
    """Return the targets of the links and images in the prose of ``text``, in order."""
    return [bracketed or plain for bracketed, plain in LINK.findall(prose(text))]


def links(page):
    return link_targets(page.read_text())


def test_the_link_pattern_finds_links_and_images_but_not_code():
    text = ('See [a](docs/a.md#x) and ![b](images/b.png "B"), not `[c](c.md)`.\n'
            '```\n[d](d.md)\n```\n[e](<e f.md>)\n')
    assert link_targets(text) == ['docs/a.md#x', 'images/b.png', 'e f.md']
    assert anchors('# The CLI: `lake-coverage`\n## Maps\n## Maps\n') == \
        {'the-cli-lake-coverage', 'maps', 'maps-1'}


@pytest.mark.parametrize('page', PAGES, ids=[str(p.relative_to(REPOSITORY)) for p in PAGES])
def test_relative_links_and_images_resolve(page):
    broken = []
    for target in links(page):
        if re.match(r'^[a-z][a-z0-9+.-]*:', target):
            continue  # http:, https:, mailto: are not files of the repository
        path, _, anchor = target.partition('#')
        destination = (page.parent / path).resolve() if path else page
        if not destination.exists():
            broken.append(f'{target}: no such file')
        elif anchor and destination.suffix == '.md' and \
                anchor not in anchors(destination.read_text()):
            broken.append(f'{target}: no heading #{anchor} in {destination.name}')
    assert broken == [], f'{page.name}: ' + '; '.join(broken)


def test_the_readme_links_every_page_of_docs():
    linked = {(REPOSITORY / target.partition('#')[0]).resolve()
              for target in links(REPOSITORY / 'README.md')}
    unlinked = [page.name for page in PAGES[1:] if page.resolve() not in linked]
    assert unlinked == []

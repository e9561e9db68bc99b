# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The documentation site builds cleanly and its generated blocks are current.

``doc/`` is a Sphinx project in MyST Markdown (what rosdoc2 builds); it is
built here with warnings as errors, so a broken link or anchor, a missing
page or a page in no toctree fails. The commands of its pages are run by
test_docs_commands.py, its topic tables checked by test_docs_topics.py.
"""

from pathlib import Path
import re
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / 'doc'


def _run(*args, timeout=600):
    return subprocess.run([sys.executable, *args], cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout)


KINDS = ('tutorials', 'how-to', 'reference', 'explanation')


def test_sphinx_builds_without_warnings(tmp_path):
    # A copy of doc/ (and the bench/README.md it includes) with one new page per kind:
    # each must be picked up by its kind's toctree glob, with no index edited.
    source = tmp_path / 'src'
    shutil.copytree(DOC, source / 'doc', ignore=shutil.ignore_patterns('_build', '__pycache__'))
    (source / 'bench').mkdir()
    shutil.copy(ROOT / 'bench' / 'README.md', source / 'bench' / 'README.md')
    for kind in KINDS:
        (source / 'doc' / kind / 'zz_new_page.md').write_text(f'# A new {kind} page\n')
    html = tmp_path / 'html'
    run = _run('-m', 'sphinx', '-W', '--keep-going', '-q', '-j', '1', '-b', 'html',
               '-d', str(tmp_path / 'doctrees'), str(source / 'doc'), str(html))
    assert run.returncode == 0, run.stdout
    built = {p.relative_to(html).with_suffix('').as_posix() for p in html.rglob('*.html')}
    sources = {p.relative_to(DOC).with_suffix('').as_posix() for p in DOC.rglob('*.md')}
    assert sources <= built, sources - built
    for kind in KINDS:
        index = (html / kind / 'index.html').read_text(encoding='utf-8')
        assert 'href="zz_new_page.html"' in index, kind


def test_generated_blocks_are_what_the_code_prints():
    run = _run(str(DOC / 'generated_blocks.py'), '--check')
    assert run.returncode == 0, run.stdout


def test_cli_reference_has_the_help_of_every_command():
    top = _run('-m', 'planet_gear_ros', '--help')
    assert top.returncode == 0, top.stdout
    commands = re.search(r'\{([a-z_,]+)\}', top.stdout)[1].split(',')
    page = (DOC / 'reference' / 'cli.md').read_text(encoding='utf-8')
    documented = re.findall(r'<!-- generated text: (\w*) ?--help -->', page)
    assert documented == [''] + commands


def test_links_of_the_readmes_point_to_files():
    # README.md and bench/README.md are read on GitHub, outside the Sphinx build.
    broken = []
    for page in (ROOT / 'README.md', ROOT / 'bench' / 'README.md'):
        text = page.read_text(encoding='utf-8')
        for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', text):
            if '://' not in target and not (page.parent / target).exists():
                broken.append(f'{page.relative_to(ROOT)}: {target}')
    assert not broken

"""mkdocs hook: the pages link the pictures where they live, in ../figures/ (so that they show
on a code host too); the site copies that folder in and points the links at the copy."""

from pathlib import Path

from mkdocs.structure.files import File

FIGURES = Path(__file__).resolve().parents[1] / "figures"


def on_files(files, config):
    for path in sorted(FIGURES.iterdir()):
        if path.suffix in {".png", ".gif", ".md"}:
            files.append(File(f"figures/{path.name}", str(FIGURES.parent), config["site_dir"],
                              config["use_directory_urls"]))
    return files


def on_page_markdown(markdown, page, config, files):
    return markdown.replace("](../figures/", "](figures/")

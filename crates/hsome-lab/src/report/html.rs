//! `report.html`: a run folder's `report.md` as one file a browser opens offline. Its
//! figures are inlined as the folder's SVGs (so it needs no image beside it and scales
//! without blur), its tables are HTML tables, and each video linked as MP4 gets a `<video>`
//! player (the MP4 stays in `videos/`, relative to the report, which keeps the file small).

use anyhow::{Context, Result};
use pulldown_cmark::{CowStr, Event, LinkType, Options, Parser, Tag, TagEnd, html};
use std::path::Path;

/// The page's style: readable widths, tables with rules, figures that fit the window.
const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;\
padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;margin:1em 0;\
font-size:0.9em}th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:left}\
th{background:#f0f0f0}figure.svg svg{max-width:100%;height:auto}video,img{max-width:100%}\
code{background:#f4f4f4;padding:0 0.2em}";

/// Writes `<folder>/report.html` from the folder's `report.md` and figures, whole or not at
/// all.
pub(crate) fn write(folder: &Path) -> Result<()> {
    let page = render(folder)?;
    crate::output::write_atomically(&folder.join("report.html"), page.as_bytes())
}

/// `report.md` of `folder` as HTML, figures inlined from the folder's SVGs.
pub(crate) fn render(folder: &Path) -> Result<String> {
    let path = folder.join("report.md");
    let markdown = crate::input::read_text(&path, "a run's report", crate::input::MAX_TEXT_BYTES)?;
    let mut title = String::new();
    let mut in_title = false;
    let mut events = Vec::new();
    let mut skip_image_text = false;
    for event in Parser::new_ext(&markdown, Options::ENABLE_TABLES) {
        match event {
            Event::Start(Tag::Heading { level, .. })
                if level == pulldown_cmark::HeadingLevel::H1 && title.is_empty() =>
            {
                in_title = true;
                events.push(Event::Start(Tag::Heading {
                    level,
                    id: None,
                    classes: Vec::new(),
                    attrs: Vec::new(),
                }));
            }
            Event::Text(t) if in_title => {
                title.push_str(&t);
                events.push(Event::Text(t));
            }
            Event::End(TagEnd::Heading(l)) => {
                in_title = false;
                events.push(Event::End(TagEnd::Heading(l)));
            }
            Event::Start(Tag::Image { dest_url, .. }) => match inline_svg(folder, &dest_url)? {
                Some(svg) => {
                    events.push(Event::Html(CowStr::from(format!(
                        "<figure class=\"svg\">{svg}</figure>"
                    ))));
                    skip_image_text = true;
                }
                None => {
                    events.push(Event::Html(CowStr::from(format!(
                        "<img src=\"{}\" alt=\"",
                        escape(&dest_url)
                    ))));
                }
            },
            Event::End(TagEnd::Image) => {
                if skip_image_text {
                    skip_image_text = false;
                } else {
                    events.push(Event::Html(CowStr::from("\">")));
                }
            }
            Event::Text(t) if skip_image_text => drop(t),
            Event::Text(t) if !events.is_empty() && ends_in_img_alt(&events) => {
                events.push(Event::Html(CowStr::from(escape(&t))));
            }
            Event::Start(Tag::Link {
                link_type: LinkType::Inline,
                ref dest_url,
                ..
            }) if dest_url.ends_with(".mp4") => {
                events.push(Event::Html(CowStr::from(format!(
                    "<video controls preload=\"metadata\" src=\"{}\"></video><br>",
                    escape(dest_url)
                ))));
                events.push(event.clone());
            }
            other => events.push(other),
        }
    }
    let mut body = String::new();
    html::push_html(&mut body, events.into_iter());
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(&title)
    ))
}

/// Whether the last event opened an `<img alt="`, whose text must be escaped into it.
fn ends_in_img_alt(events: &[Event<'_>]) -> bool {
    matches!(events.last(), Some(Event::Html(h)) if h.starts_with("<img ") && h.ends_with("alt=\""))
}

/// The SVG beside a figure's PNG (`profiles.png` -> `profiles.svg`), without its XML
/// declaration, if the folder holds it.
fn inline_svg(folder: &Path, dest: &str) -> Result<Option<String>> {
    let Some(stem) = dest.strip_suffix(".png") else {
        return Ok(None);
    };
    // Only the folder's own figures: a link that leaves the folder is left a link.
    if stem.contains("..") || stem.starts_with('/') {
        return Ok(None);
    }
    let svg = folder.join(format!("{stem}.svg"));
    if !svg.is_file() {
        return Ok(None);
    }
    let text = crate::input::read_text(&svg, "a figure", crate::input::MAX_TEXT_BYTES)
        .with_context(|| format!("inlining {} into report.html", svg.display()))?;
    let start = text.find("<svg").unwrap_or(0);
    Ok(Some(text[start..].to_owned()))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_are_inlined_videos_get_a_player_and_tables_stay_tables() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path();
        std::fs::write(
            f.join("report.md"),
            "# Double & tap\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n\
             ![Joint angles](profiles.png)\n\n![trial 0](videos/trial-00.gif)\n\n\
             ([MP4](videos/trial-00.mp4), 13.6 s)\n\n![gone](missing.png)\n",
        )
        .unwrap();
        std::fs::write(
            f.join("profiles.svg"),
            "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\"><text>curve</text></svg>\n",
        )
        .unwrap();
        let page = render(f).unwrap();
        assert!(page.starts_with("<!DOCTYPE html>"), "{page}");
        assert!(page.contains("<title>Double &amp; tap</title>"), "{page}");
        assert!(
            page.contains("<table>") && page.contains("<td>2</td>"),
            "{page}"
        );
        assert!(
            page.contains("<figure class=\"svg\"><svg width=\"10\""),
            "{page}"
        );
        assert!(
            !page.contains("<?xml"),
            "the declaration is not inlined: {page}"
        );
        assert!(!page.contains("profiles.png"), "{page}");
        assert!(
            page.contains("<img src=\"videos/trial-00.gif\" alt=\"trial 0\">"),
            "{page}"
        );
        assert!(
            page.contains("<video controls preload=\"metadata\" src=\"videos/trial-00.mp4\">"),
            "{page}"
        );
        // A figure without its SVG stays an image.
        assert!(
            page.contains("<img src=\"missing.png\" alt=\"gone\">"),
            "{page}"
        );
    }
}

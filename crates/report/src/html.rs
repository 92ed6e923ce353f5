//! A self-contained HTML report page: headings, paragraphs, tables, SVG figures by relative
//! path, recorded sessions played back on a canvas and pretty-printed JSON, with a small inline
//! style sheet and script and no external assets.

/// The drawing of a live scene on a canvas (a flat picture, or a solid with a camera one can
/// turn), shared by `tsl play --web`'s page and the report's replays.
pub const SCENE_JS: &str = include_str!("html/scene.js");
/// The replays' player.
const REPLAY_JS: &str = include_str!("html/replay.js");

/// A report page, built block by block and rendered with [`Report::render`].
#[derive(Debug, Clone, Default)]
pub struct Report {
    title: String,
    blocks: Vec<String>,
    /// A block holds a replay: the page carries the player.
    replays: bool,
}

const STYLE: &str = "\
body { font-family: system-ui, sans-serif; max-width: 60rem; margin: 2rem auto; padding: 0 1rem; color: #222; line-height: 1.5; }
h1 { border-bottom: 2px solid #1f77b4; padding-bottom: .3rem; }
h2 { margin-top: 2.2rem; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 1rem 0; font-variant-numeric: tabular-nums; font-size: .9rem; display: block; max-width: 100%; overflow-x: auto; }
th, td { border: 1px solid #ccc; padding: .25rem .5rem; text-align: right; }
th { font-weight: 600; }
th { background: #f0f4f8; }
td:first-child, th:first-child { text-align: left; }
figure { margin: 1.5rem 0; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; font-size: .9rem; }
figure.replay canvas { width: 100%; aspect-ratio: 16 / 10; background: #000; display: block; }
figure.replay .numbers { background: none; border: none; padding: 0; margin: .3rem 0; }
pre { background: #f7f7f7; border: 1px solid #e4e4e4; padding: .8rem; overflow-x: auto; font-size: .85rem; }
";

impl Report {
    /// An empty report; `title` is the page title and the top heading.
    pub fn new(title: &str) -> Self {
        Report { title: title.to_string(), blocks: Vec::new(), replays: false }
    }

    /// A paragraph of plain text (escaped).
    pub fn paragraph(&mut self, text: &str) -> &mut Self {
        self.push(format!("<p>{}</p>", escape_html(text)))
    }

    /// A section heading (`<h2>`).
    pub fn heading(&mut self, text: &str) -> &mut Self {
        self.push(format!("<h2>{}</h2>", escape_html(text)))
    }

    /// A table: a header row and rows of already formatted cells, all escaped.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) -> &mut Self {
        let cells = |tag: &str, row: &mut dyn Iterator<Item = &str>| {
            row.map(|c| format!("<{tag}>{}</{tag}>", escape_html(c))).collect::<String>()
        };
        let mut html =
            format!("<table>\n<thead><tr>{}</tr></thead>\n<tbody>\n", cells("th", &mut header.iter().copied()));
        for row in rows {
            html += &format!("<tr>{}</tr>\n", cells("td", &mut row.iter().map(String::as_str)));
        }
        html += "</tbody>\n</table>";
        self.push(html)
    }

    /// A figure that refers to an image file by relative path (e.g. "plots/teacher_loss.svg"),
    /// with a caption.
    pub fn figure(&mut self, path: &str, caption: &str) -> &mut Self {
        let (path, caption) = (escape_html(path), escape_html(caption));
        self.push(format!(
            "<figure>\n<img src=\"{path}\" alt=\"{caption}\">\n<figcaption>{caption}</figcaption>\n</figure>"
        ))
    }

    /// A recorded session played back on a canvas (Play, a slider, a drag turns a 3-D scene's
    /// camera), from its film: the JSON text `tsl play` writes (`tsl_play::film`).
    pub fn replay(&mut self, film: &str, caption: &str) -> &mut Self {
        self.replays = true;
        // JSON has `</` only inside strings, where `<\/` reads the same.
        let film = film.replace("</", "<\\/");
        let caption = escape_html(caption);
        self.push(format!(
            "<figure class=\"replay\">\n<canvas width=\"960\" height=\"600\"></canvas>\n\
             <div><button>Play</button> <input type=\"range\" min=\"0\" max=\"0\" value=\"0\"> <span class=\"at\"></span></div>\n\
             <pre class=\"numbers\"></pre>\n<figcaption>{caption}</figcaption>\n\
             <script type=\"application/json\">{film}</script>\n</figure>"
        ))
    }

    /// The page's opening picture: each recorded session's replay (`films`: name and film),
    /// or, with none, the `lead` figure (path, caption).
    pub fn opening(&mut self, films: &[(String, String)], lead: Option<(&str, &str)>) -> &mut Self {
        for (name, film) in films {
            self.replay(film, &format!("The recorded session `{name}` played back (replays/{name}.json, written by `tsl play --record`); a drag turns a 3-D scene."));
        }
        if let (true, Some((path, caption))) = (films.is_empty(), lead) {
            self.figure(path, caption);
        }
        self
    }

    /// A pretty-printed JSON value in a `<pre>` block, with a caption.
    pub fn json(&mut self, caption: &str, value: &serde_json::Value) -> &mut Self {
        let text = serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("(cannot print JSON: {e})"));
        let (caption, text) = (escape_html(caption), escape_html(&text));
        self.push(format!("<figure>\n<figcaption>{caption}</figcaption>\n<pre>{text}</pre>\n</figure>"))
    }

    /// The full HTML5 document.
    pub fn render(&self) -> String {
        let title = escape_html(&self.title);
        let mut html = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{title}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n"
        );
        for block in &self.blocks {
            html += block;
            html.push('\n');
        }
        if self.replays {
            html += &format!("<script>\n{SCENE_JS}\n{REPLAY_JS}</script>\n");
        }
        html += "</body>\n</html>\n";
        html
    }

    fn push(&mut self, block: String) -> &mut Self {
        self.blocks.push(block);
        self
    }
}

/// Escapes `&`, `<`, `>`, `"` and `'` for use in HTML text and attribute values.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_text_and_holds_figures_and_json() {
        let mut report = Report::new("Run <1>");
        report
            .heading("Results & errors")
            .paragraph("<script>alert(1)</script>")
            .table(&["arm", "p50"], &[vec!["<script>x</script>".into(), "0.004".into()]])
            .figure("plots/teacher_loss.svg", "Teacher \"loss\"")
            .json("summary.json", &serde_json::json!({ "p50": 0.004, "arm": "5R" }));
        let html = report.render();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.trim_end().ends_with("</html>"));
        assert!(!html.contains("<script>"), "unescaped script tag");
        assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
        assert!(html.contains("<td>&lt;script&gt;x&lt;/script&gt;</td>"));
        assert!(html.contains("<title>Run &lt;1&gt;</title>"));
        assert!(html.contains("<h2>Results &amp; errors</h2>"));
        assert!(html.contains("src=\"plots/teacher_loss.svg\""));
        assert!(html.contains("Teacher &quot;loss&quot;"));
        assert!(html.contains("&quot;p50&quot;: 0.004"));
        assert!(html.contains("&quot;arm&quot;: &quot;5R&quot;"));
        assert!(html.contains("<style>") && !html.contains("http"));
    }

    #[test]
    fn a_replay_carries_its_film_and_the_player_once() {
        let film = r#"{"tsl_film":1,"frames":[{"title":"a </script> b"}]}"#;
        let mut report = Report::new("r");
        assert!(!report.render().contains("rebuildFrames"), "no player without a replay");
        report.replay(film, "one").replay(film, "two");
        let html = report.render();
        assert_eq!(html.matches("<figure class=\"replay\">").count(), 2);
        assert_eq!(html.matches("function rebuildFrames").count(), 1, "the player once");
        assert_eq!(html.matches("function drawScene").count(), 1);
        assert!(html.contains(r#""a <\/script> b""#), "the film cannot end its script");
        assert_eq!(html.matches("</script>").count(), 3);
    }

    #[test]
    fn escape_html_of_all_specials() {
        assert_eq!(escape_html("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
        assert_eq!(escape_html(""), "");
        assert_eq!(Report::new("").render().matches("<h1>").count(), 1);
    }
}

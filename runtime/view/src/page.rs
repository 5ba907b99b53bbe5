//! One self-contained HTML page: the template, the vendored libraries
//! (`assets/vendor/`, their licences beside them), the view's own script
//! and style, and the page's data as JSON.

use serde_json::Value;

const TEMPLATE: &str = include_str!("../assets/page.html");
const VIEW_JS: &str = include_str!("../assets/view.js");
const VIEW_CSS: &str = include_str!("../assets/view.css");
const THREE: &str = include_str!("../assets/vendor/three/three.module.min.js");
const ORBIT: &str = include_str!("../assets/vendor/three/OrbitControls.js");
const UPLOT: &str = include_str!("../assets/vendor/uplot/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../assets/vendor/uplot/uPlot.min.css");

/// Text safe inside an HTML element or attribute.
fn escaped(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page of `data` (its `kind` is `run`, `sweep` or `optimize`). A sweep's
/// page draws no 3D scene and leaves three.js out.
pub fn html(title: &str, subtitle: &str, data: &Value) -> String {
    let three = data["kind"] != "sweep";
    // `</` would end the script element the JSON sits in; `<\/` is the same JSON.
    let json = data.to_string().replace("</", "<\\/");
    let mut out = String::with_capacity(json.len() + THREE.len() + 200_000);
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let end = start
            + rest[start..]
                .find("}}")
                .expect("the template closes every {{");
        let piece = match &rest[start + 2..end] {
            "TITLE" => escaped(title),
            "SUBTITLE" => escaped(subtitle),
            "DATA" => json.clone(),
            "THREE" if three => THREE.to_string(),
            "ORBIT" if three => ORBIT.to_string(),
            "THREE" | "ORBIT" => String::new(),
            "UPLOT" => UPLOT.to_string(),
            "UPLOT_CSS" => UPLOT_CSS.to_string(),
            "VIEW_JS" => VIEW_JS.to_string(),
            "VIEW_CSS" => VIEW_CSS.to_string(),
            other => panic!("the template names an unknown piece `{other}`"),
        };
        out.push_str(&piece);
        rest = &rest[end + 2..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_page_holds_its_data_and_libraries_and_nothing_escapes_its_script() {
        let data = json!({ "kind": "run", "note": "</script><b>" });
        let page = html("a <title>", "sub", &data);
        assert!(page.contains("<title>a &lt;title&gt;</title>"));
        assert!(page.contains(r#""note":"<\/script><b>""#));
        assert!(page.contains("Copyright 2010-2024 Three.js Authors"));
        assert!(!page.contains("{{"), "every piece is filled");
        // The vendored scripts must not end their own elements early.
        for lib in [THREE, ORBIT, UPLOT, VIEW_JS] {
            assert!(!lib.contains("</script"));
        }
        let sweep = html("s", "", &json!({ "kind": "sweep" }));
        assert!(
            !sweep.contains("Three.js Authors"),
            "a sweep page leaves three.js out"
        );
    }
}

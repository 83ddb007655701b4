//! The manual's style sheet.

pub const STYLE: &str = "\
:root{--fg:#1f2430;--muted:#5d6676;--line:#d9dee6;--soft:#f3f5f8;--accent:#0b5cad}
*{box-sizing:border-box}
body{margin:0;color:var(--fg);font:16px/1.55 system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif}
a{color:var(--accent);text-decoration:none}a:hover{text-decoration:underline}
.page{display:grid;grid-template-columns:15rem minmax(0,1fr);gap:2.5rem;max-width:84rem;margin:0 auto;padding:0 1.5rem}
nav.toc{position:sticky;top:0;align-self:start;max-height:100vh;overflow:auto;padding:1.6rem 0 2rem;font-size:.9rem;line-height:1.4}
nav.toc ul{list-style:none;margin:0;padding:0}nav.toc li{margin:.35em 0}
nav.toc ul ul{margin:.25em 0 .5em .9em;font-size:.92em}nav.toc ul ul li{margin:.2em 0}
.toc-title{font-weight:700;font-size:1.1rem;margin:0 0 .8rem}.toc-extra{border-top:1px solid var(--line);padding-top:.7rem;margin-top:1rem}
main{min-width:0;padding:1.2rem 0 5rem;max-width:62rem}
header{border-bottom:3px solid var(--accent);padding-bottom:.6rem;margin-bottom:1rem}
header+h2{margin-top:1.2em}
h1{font-size:2.1rem;margin:.3rem 0 .2rem}.lead{font-size:1.12rem;margin:.2rem 0}.meta{color:var(--muted);font-size:.85rem;margin:.3rem 0 0}.meta code{white-space:nowrap}
h2{font-size:1.5rem;border-bottom:1px solid var(--line);padding-bottom:.2em;margin:2.2em 0 .6em}
h3{font-size:1.2rem;margin:1.8em 0 .4em}h4{font-size:1.02rem;margin:1.6em 0 .3em}
p,li{max-width:48rem}li{margin:.25em 0}
code{font-family:ui-monospace,'DejaVu Sans Mono',Menlo,monospace;font-size:.86em;background:var(--soft);padding:.05em .25em;border-radius:3px}
pre{background:#f6f8fa;border:1px solid var(--line);border-radius:6px;padding:.8em 1em;overflow:auto;line-height:1.4}
pre code{background:none;padding:0;font-size:.85rem}
table{border-collapse:collapse;margin:.8em 0 1.2em;font-size:.9rem;width:100%}
th,td{text-align:left;vertical-align:top;padding:.38em .6em;border-bottom:1px solid var(--line)}
th{background:var(--soft);font-weight:600;border-bottom:2px solid var(--line)}
table.narrow{width:auto}
td.name{white-space:nowrap}td.num{white-space:nowrap}
.vr{display:block;color:var(--muted);font-size:.78em}
.array .vr{display:inline}
.du{display:block;color:var(--muted);font-size:.85em}
.intro{color:var(--muted);margin:.2em 0 .4em}
.groups{background:var(--soft);border-radius:6px;padding:.5em 1em;font-size:.92rem}.groups p{margin:.35em 0;max-width:none}
ul.enum{margin:.3em 0 0;padding-left:1.2em}
tr:target,td:target{background:#fff4c8}
figure{margin:1em 0 1.5em}figure svg{width:100%;height:auto;display:block;border:1px solid var(--line);border-radius:6px}
figcaption{color:var(--muted);font-size:.88rem;margin-top:.4em}
@media (max-width:62rem){.page{display:block}nav.toc{position:static;max-height:none;border-bottom:1px solid var(--line)}nav.toc ul ul{display:none}}
";

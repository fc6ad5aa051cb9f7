// A static file server with HTTP range requests (Foxglove's remote-file source reads the
// MCAP by ranges). Usage: node serve.js ROOT_DIR SITE_DIR MCAP LAYOUT PORT_FILE
const http = require("http");
const fs = require("fs");
const path = require("path");
const [root, site, mcap, layout, portFile] = process.argv.slice(2);
const types = { ".html": "text/html", ".js": "text/javascript", ".json": "application/json",
  ".wasm": "application/wasm", ".png": "image/png", ".mcap": "application/octet-stream",
  ".ttf": "font/ttf", ".woff2": "font/woff2", ".svg": "image/svg+xml" };
function resolve(url) {
  const p = decodeURIComponent(new URL(url, "http://x").pathname);
  if (p === "/" || p === "/index.html") return path.join(site, "index.html");
  if (p === "/boot.js") return path.join(site, "boot.js");
  if (p === "/layout.json") return layout;
  if (p === "/demo.mcap") return mcap;
  if (p.startsWith("/node_modules/")) return path.join(root, p);
  return null;
}
const server = http.createServer((req, res) => {
  const file = resolve(req.url);
  let stat;
  try { stat = file && fs.statSync(file); } catch { stat = null; }
  if (!stat || !stat.isFile()) { res.writeHead(404); res.end(); return; }
  const headers = { "Content-Type": types[path.extname(file)] || "application/octet-stream",
    "Accept-Ranges": "bytes", "Access-Control-Allow-Origin": "*", "Cache-Control": "no-store" };
  const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range || "");
  if (range) {
    const start = range[1] === "" ? stat.size - Number(range[2]) : Number(range[1]);
    const end = range[1] !== "" && range[2] !== "" ? Math.min(Number(range[2]), stat.size - 1) : stat.size - 1;
    res.writeHead(206, { ...headers, "Content-Range": `bytes ${start}-${end}/${stat.size}`, "Content-Length": end - start + 1 });
    fs.createReadStream(file, { start, end }).pipe(res);
  } else {
    res.writeHead(200, { ...headers, "Content-Length": stat.size });
    if (req.method === "HEAD") res.end(); else fs.createReadStream(file).pipe(res);
  }
});
server.listen(0, "127.0.0.1", () => fs.writeFileSync(portFile, String(server.address().port)));

// A TCP relay between Foxglove Studio 1.48 and `dynfts run --live`. Studio 1.48 (the last
// open-source Studio) asks for the subprotocol `foxglove.websocket.v1`; the Foxglove SDK
// serves the same protocol under its newer name, `foxglove.sdk.v1` (Foxglove: "identical
// except for the name"; Lichtblick and Flora accept both). The relay renames it in the
// handshake's two headers and passes every other byte through unchanged.
// SIGUSR2 holds the server's bytes (the run goes on; the server drops what a slow client
// misses), so that check.js counts pixels on a page that has stopped redrawing.
// Usage: node proxy.js UPSTREAM_PORT PORT_FILE
const net = require("net");
const fs = require("fs");
const [upstreamPort, portFile] = process.argv.slice(2);
const OLD = "foxglove.websocket.v1";
const NEW = "foxglove.sdk.v1";

// Calls `done(head, rest)` with the HTTP head (through the blank line) and what follows.
function readHead(socket, done) {
  let buf = Buffer.alloc(0);
  const onData = (chunk) => {
    buf = Buffer.concat([buf, chunk]);
    const end = buf.indexOf("\r\n\r\n");
    if (end < 0) return;
    socket.removeListener("data", onData);
    socket.pause();
    done(buf.subarray(0, end + 4).toString("latin1"), buf.subarray(end + 4));
  };
  socket.on("data", onData);
}

const upstreams = [];
let held = false;
process.on("SIGUSR2", () => {
  held = true;
  for (const [upstream, client] of upstreams) {
    upstream.unpipe(client);
    upstream.pause();
  }
});

const server = net.createServer((client) => {
  const upstream = net.connect(Number(upstreamPort), "127.0.0.1");
  const close = () => { client.destroy(); upstream.destroy(); };
  client.on("error", close);
  upstream.on("error", close);
  readHead(client, (head, rest) => {
    upstream.write(head.split(OLD).join(NEW), "latin1");
    if (rest.length) upstream.write(rest);
    readHead(upstream, (reply, more) => {
      client.write(reply.split(NEW).join(OLD), "latin1");
      if (more.length) client.write(more);
      client.pipe(upstream);
      client.resume();
      upstreams.push([upstream, client]);
      if (!held) {
        upstream.pipe(client);
        upstream.resume();
      }
    });
  });
});
server.listen(0, "127.0.0.1", () => fs.writeFileSync(portFile, String(server.address().port)));

// A Foxglove WebSocket client for the tests: Foxglove's own FoxgloveClient (@foxglove/ws-protocol)
// over the ws package.  It connects to URL, subscribes to every channel advertised, and prints
// one JSON object per line: the server info, each advertisement, and each message with its data
// in base64.  It closes the connection after SECONDS, or exits without closing it (a client
// that vanishes mid-stream) after MESSAGES messages when a third argument is given.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, seconds, vanishAfter] = process.argv.slice(2);
if (!url || !seconds) {
  console.error("usage: node client.js URL SECONDS [MESSAGES]");
  process.exit(2);
}
const print = (event) => process.stdout.write(JSON.stringify(event) + "\n");
// The Foxglove SDK server speaks the protocol under the subprotocol name foxglove.sdk.v1.
const ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const topics = new Map();
let received = 0;

client.on("open", () => print({ event: "open", subprotocol: ws.protocol }));
client.on("error", (error) => print({ event: "error", message: String(error && error.message) }));
client.on("close", () => print({ event: "close" }));
client.on("serverInfo", (info) => print({ event: "serverInfo", info }));
client.on("advertise", (channels) => {
  for (const channel of channels) {
    print({ event: "advertise", channel });
    const subscription = client.subscribe(channel.id);
    topics.set(subscription, channel.topic);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const bytes = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
  print({ event: "message", topic: topics.get(subscriptionId), timestamp: String(timestamp),
          data: bytes.toString("base64") });
  received += 1;
  if (vanishAfter !== undefined && received >= Number(vanishAfter)) {
    process.exit(0);
  }
});
setTimeout(() => {
  client.close();
  setTimeout(() => process.exit(0), 200);
}, Number(seconds) * 1000);

// A Foxglove WebSocket client for the tests: Foxglove's own FoxgloveClient (@foxglove/ws-protocol)
// over the ws package.  It connects to URL, subscribes to every channel advertised, and prints
// one JSON object per line: the server info, each advertisement, each message with its data
// in base64, and each time the server broadcasts.  It closes the connection after SECONDS, or exits without closing it (a client
// that vanishes mid-stream) after MESSAGES messages when a third argument is given.
//
// FOXGLOVE_PARAMETER_REQUESTS, if set, is a JSON list of parameter requests made one after
// another once the server has said hello: {"get": [NAME, ...]} or {"set": [{"name", "value"}]}.
// Each reply is printed as a parameterValues event with the request's index as its id, and the
// client closes once the last has come.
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
const requests = JSON.parse(process.env.FOXGLOVE_PARAMETER_REQUESTS || "[]");
let nextRequest = 0;
const requestNext = () => {
  if (nextRequest >= requests.length) {
    client.close();
    setTimeout(() => process.exit(0), 200);
    return;
  }
  const request = requests[nextRequest];
  const id = String(nextRequest);
  nextRequest += 1;
  if (request.get !== undefined) {
    client.getParameters(request.get, id);
  } else {
    client.setParameters(request.set, id);
  }
};
client.on("serverInfo", (info) => {
  print({ event: "serverInfo", info });
  if (requests.length > 0) {
    requestNext();
  }
});
client.on("parameterValues", ({ parameters, id }) => {
  print({ event: "parameterValues", id, parameters });
  requestNext();
});
client.on("time", ({ timestamp }) => print({ event: "time", timestamp: String(timestamp) }));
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

// Talking to rtls serve: REST under /api/ and the WebSocket /ws (docs/server.md). A ?token= in the
// page URL is passed on: as a Bearer header on fetches and as ?token= plus a "token" field on /ws
// (browsers cannot set headers on a WebSocket).

const token = new URLSearchParams(location.search).get("token");

export async function getJson(path) {
  const headers = token ? { Authorization: `Bearer ${token}` } : {};
  const res = await fetch(path, { headers, cache: "no-store" });
  if (!res.ok) throw new Error(`${path}: HTTP ${res.status}`);
  return res.json();
}

/**
 * A WebSocket subscription to every tag that reconnects by itself (0.5 s doubling to 5 s).
 * onMessage(obj) gets each parsed frame; onState(state, detail) gets "connecting", "live",
 * "reconnecting"; onOpen() runs after each (re)connection so the caller can re-read REST state.
 */
export class LiveStream {
  constructor({ onMessage, onState, onOpen }) {
    Object.assign(this, { onMessage, onState, onOpen });
    this.delay = 500;
    this.frames = 0;
    this.connect();
  }

  url() {
    const u = new URL("/ws", location.href);
    u.protocol = location.protocol === "https:" ? "wss:" : "ws:";
    if (token) u.searchParams.set("token", token);
    return u.href;
  }

  connect() {
    this.onState(this.frames ? "reconnecting" : "connecting");
    const ws = new WebSocket(this.url());
    this.ws = ws;
    ws.onopen = () => {
      this.delay = 500;
      ws.send(JSON.stringify(token ? { subscribe: "*", token } : { subscribe: "*" }));
      this.onState("live");
      this.onOpen();
    };
    ws.onmessage = (ev) => {
      this.frames++;
      // one JSON object per text frame (docs/server.md); JSON lines are taken too
      for (const line of String(ev.data).split("\n")) {
        if (!line.trim()) continue;
        let msg;
        try {
          msg = JSON.parse(line);
        } catch {
          console.warn("rtls: dropped a frame that is not JSON:", line.slice(0, 80));
          continue;
        }
        this.onMessage(msg);
      }
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.onState("reconnecting", `retry in ${(this.delay / 1000).toFixed(1)} s`);
      setTimeout(() => this.connect(), this.delay);
      this.delay = Math.min(this.delay * 2, 5000);
    };
    ws.onerror = () => ws.close();
  }
}

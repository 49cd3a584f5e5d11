// Talking to rtls serve: REST under /api/ and the WebSocket /ws (docs/server.md). The token (read
// or write) is given in the page address after '#': `/#token=SECRET`. A fragment is never sent to
// the server, and it is taken out of the address bar (and so out of the browser's history) at once;
// the tab keeps it in sessionStorage for reloads. It goes as a Bearer header on fetches and as a
// "token" field of the subscribe message on /ws (browsers cannot set headers on a WebSocket; a
// token in the /ws URL would end up in proxy logs).

function takeToken() {
  const fragment = new URLSearchParams(location.hash.slice(1));
  const query = new URLSearchParams(location.search); // older links: ?token= (also stripped)
  const given = fragment.get("token") ?? query.get("token");
  if (given !== null) {
    fragment.delete("token");
    query.delete("token");
    const rest = fragment.toString();
    const search = query.toString();
    history.replaceState(null, "", `${location.pathname}${search ? `?${search}` : ""}${rest ? `#${rest}` : ""}`);
    try {
      sessionStorage.setItem("rtls-token", given);
    } catch {
      // storage disabled: the token lives for this page only
    }
    return given;
  }
  try {
    return sessionStorage.getItem("rtls-token");
  } catch {
    return null;
  }
}

const token = takeToken();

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

// Boots Foxglove Studio's App with the layout under test held in memory, no accounts,
// no telemetry, and the data source that the URL's ds parameters open: a remote file, or
// a Foxglove WebSocket (a live run).
(async () => {
  const layoutData = await (await fetch("/layout.json")).json();
  const now = new Date().toISOString();
  const layouts = new Map([
    ["dynfts", {
      id: "dynfts",
      name: "dynfts",
      permission: "CREATOR_WRITE",
      baseline: { data: layoutData, savedAt: now },
      working: undefined,
      syncInfo: undefined,
    }],
  ]);
  const layoutStorage = {
    async list() { return [...layouts.values()]; },
    async get(_ns, id) { return layouts.get(id); },
    async put(_ns, layout) { layouts.set(layout.id, layout); return layout; },
    async delete(_ns, id) { layouts.delete(id); },
    async importLayouts() {},
    async migrateUnnamespacedLayouts() {},
  };
  const values = new Map(Object.entries({
    launchPreference: "web",
    "telemetry.telemetryEnabled": false,
    "telemetry.crashReportingEnabled": false,
    "updates.enabled": false,
    hideSignInPrompt: true,
    "ui.open-dialog-startup": false,
    colorScheme: "light",
    timezone: "UTC",
  }));
  const listeners = new Map();
  const appConfiguration = {
    get: (key) => values.get(key),
    async set(key, value) {
      values.set(key, value);
      for (const cb of listeners.get(key) ?? []) cb(value);
    },
    addChangeListener(key, cb) {
      if (!listeners.has(key)) listeners.set(key, new Set());
      listeners.get(key).add(cb);
    },
    removeChangeListener(key, cb) { listeners.get(key)?.delete(cb); },
  };
  await window.initI18n?.();
  const app = React.createElement(window.App, {
    deepLinks: [window.location.href],
    appConfiguration,
    dataSources: [new window.RemoteDataSourceFactory(), new window.McapLocalDataSourceFactory(),
      new window.FoxgloveWebSocketDataSourceFactory()],
    layoutStorage,
    extensionLoaders: [],
    enableLaunchPreferenceScreen: false,
    enableGlobalCss: true,
  });
  ReactDOM.render(app, document.getElementById("root"));
  window.dynftsBooted = true;
})().catch((e) => { window.dynftsBootError = String(e && e.stack || e); });

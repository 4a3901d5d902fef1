/* poe2dh calibration report: the verdict, residuals per pose, parameters with 1-sigma bars, the tables.
   Numbers come from the page data; every string reaches the document as textContent. */
(function () {
  "use strict";

  var DATA = JSON.parse(document.getElementById("page-data").textContent);
  var R = DATA.report;
  var DEG = DATA.angle_unit === "deg";
  var U = DATA.length_unit || "length";
  var AU = DEG ? "deg" : "rad";
  var CONFIG = {displaylogo: false, responsive: true};
  var STATUS_COLOUR = {ok: "#1f77b4", fragile: "#d62728", unidentified: "#8c8c8c", convention: "#bcbd22"};

  var el = window.poe2dh.el, esc = window.poe2dh.esc;  // viewer.js, loaded first

  function g(v) {
    return v === null || v === undefined ? "-" : Number(v).toPrecision(4);
  }

  function unitOf(kind) {
    return {angle: AU, length: U, pitch: U + "/rad", scale: "1"}[kind] || "";
  }

  function shown(kind, v) {
    return v === null || v === undefined ? null : (kind === "angle" && DEG ? v * 180 / Math.PI : v);
  }

  function verdict() {
    var box = document.getElementById("verdict"), v = R.verdict;
    box.classList.add(v.ok ? "ok" : "bad");
    box.appendChild(el("div", {}, (v.ok ? "Verdict: " : "Verdict: NOT explained - ") + v.headline));
    v.details.forEach(function (d) { box.appendChild(el("div", {"class": "detail"}, d)); });
  }

  function summary() {
    var box = document.getElementById("report-summary"), t = el("table", {id: "summary-table"});
    var head = el("tr");
    ["residuals", "position RMS [" + U + "]", "position max [" + U + "]", "rotation RMS [" + AU + "]",
     "rotation max [" + AU + "]"].forEach(function (h) { head.appendChild(el("th", {}, h)); });
    t.appendChild(head);
    [["before (nominal)", R.before], ["after (actual)", R.after], ["held-out poses", R.holdout]].forEach(function (r) {
      if (!r[1]) return;
      var tr = el("tr");
      tr.appendChild(el("td", {}, r[0]));
      [r[1].position_rms, r[1].position_max, shown("angle", r[1].rotation_rms), shown("angle", r[1].rotation_max)]
        .forEach(function (v) { tr.appendChild(el("td", {"class": "num"}, g(v))); });
      t.appendChild(tr);
    });
    box.style.padding = "0 16px";
    box.appendChild(t);
    if (R.fitted) box.appendChild(el("p", {}, R.fitted));
  }

  function residualPlots() {
    var r = R.residuals, n = r.before_position.length, idx = [];
    for (var i = 1; i <= n; i++) idx.push(i);
    function perPose(id, before, after, what, unit) {
      Plotly.newPlot(id, [
        {x: idx, y: before, name: "before (nominal)", mode: "markers", type: "scatter", marker: {color: "#ff7f0e", size: 6}},
        {x: idx, y: after, name: "after (actual)", mode: "markers", type: "scatter", marker: {color: "#1f77b4", size: 6}}],
        {margin: {l: 60, r: 20, t: 30, b: 40}, title: {text: what + " residual per pose", font: {size: 13}, x: 0.01, xanchor: "left"},
         xaxis: {title: {text: "pose (measurement row)"}}, yaxis: {title: {text: what + " [" + unit + "]"}, type: "log"},
         legend: {orientation: "h", y: -0.2}}, CONFIG);
    }
    perPose("residual-plot", r.before_position, r.after_position, "position", U);
    var rot = document.getElementById("rotation-plot");
    if (r.before_rotation) {
      var f = DEG ? 180 / Math.PI : 1;
      perPose("rotation-plot", r.before_rotation.map(function (v) { return v * f; }),
              r.after_rotation.map(function (v) { return v * f; }), "rotation", AU);
    } else {
      rot.parentNode.removeChild(rot);
    }
    Plotly.newPlot("histogram-plot", [
      {x: r.before_position, type: "histogram", name: "before (nominal)", marker: {color: "#ff7f0e"}},
      {x: r.after_position, type: "histogram", name: "after (actual)", marker: {color: "#1f77b4"},
       xaxis: "x2", yaxis: "y2"}],
      {margin: {l: 50, r: 20, t: 30, b: 40}, title: {text: "histogram of position residuals", font: {size: 13}, x: 0.01, xanchor: "left"},
       grid: {rows: 1, columns: 2, pattern: "independent"}, showlegend: true, legend: {orientation: "h", y: -0.2},
       xaxis: {title: {text: "before [" + U + "]"}}, xaxis2: {title: {text: "after [" + U + "]"}},
       yaxis: {title: {text: "poses"}}}, CONFIG);
  }

  function parameterPlots() {
    var box = document.getElementById("parameter-plots");
    var list = R.plotted === "hayati" ? R.hayati : R.parameters;
    document.getElementById("parameter-heading").textContent = "Actual " + (R.plotted === "hayati" ? "hayati" :
      "standard D-H") + " parameters: deviation from the nominal table, with 1-sigma bars (fragile: red x)";
    ["angle", "length", "scale", "pitch"].forEach(function (kind) {
      var ps = list.filter(function (p) { return p.kind === kind && p.deviation !== null; });
      if (!ps.length) return;
      var div = el("div", {"class": "plot", id: "parameter-plot-" + kind});
      box.appendChild(div);
      var byStatus = {};
      ps.forEach(function (p) { (byStatus[p.status] = byStatus[p.status] || []).push(p); });
      var traces = Object.keys(byStatus).map(function (st) {
        var list = byStatus[st];
        return {type: "scatter", mode: "markers", name: st, x: list.map(function (p) { return esc(p.name); }),
          y: list.map(function (p) { return shown(kind, p.deviation); }),
          error_y: {type: "data", array: list.map(function (p) { return p.std === null ? 0 : shown(kind, p.std); }),
                    visible: true, color: STATUS_COLOUR[st] || "#444"},
          marker: {color: STATUS_COLOUR[st] || "#444", size: 7, symbol: st === "fragile" ? "x" : "circle"},
          hovertext: list.map(function (p) { return esc(p.name + ": " + p.status + (p.note ? " (" + p.note + ")" : "")); })};
      });
      Plotly.newPlot(div, traces, {margin: {l: 70, r: 20, t: 30, b: 90},
        title: {text: kind + "s: actual - nominal, 1-sigma bars", font: {size: 13}, x: 0.01, xanchor: "left"},
        xaxis: {tickangle: -45, automargin: true, type: "category"},
        yaxis: {title: {text: kind + " [" + unitOf(kind) + "]"}}, legend: {orientation: "h", y: 1.12}}, CONFIG);
    });
  }

  function paramTable(id, list) {
    var t = document.getElementById(id);
    if (!list.length) {
      t.parentNode.removeChild(t.previousElementSibling);
      t.parentNode.removeChild(t);
      return;
    }
    var head = el("tr");
    ["parameter", "value", "1-sigma", "actual - nominal", "unit", "amplification", "status", "why"].forEach(function (h) {
      head.appendChild(el("th", {}, h));
    });
    var thead = el("thead");
    thead.appendChild(head);
    t.appendChild(thead);
    var body = el("tbody");
    list.forEach(function (p) {
      var tr = el("tr", {"class": p.status});
      tr.appendChild(el("td", {"class": "name", title: p.name}, p.name));
      var v = shown(p.kind, p.value);
      tr.appendChild(el("td", {"class": "num", title: String(v)}, v === null ? "-" : Number(v).toPrecision(12)));
      tr.appendChild(el("td", {"class": "num"}, g(shown(p.kind, p.std))));
      tr.appendChild(el("td", {"class": "num"}, g(shown(p.kind, p.deviation))));
      tr.appendChild(el("td", {}, unitOf(p.kind)));
      tr.appendChild(el("td", {"class": "num"}, g(p.amplification)));
      tr.appendChild(el("td", {}, p.status === "ok" ? "ok" : p.status.toUpperCase()));
      tr.appendChild(el("td", {}, p.note));
      body.appendChild(tr);
    });
    t.appendChild(body);
  }

  verdict();
  summary();
  residualPlots();
  parameterPlots();
  paramTable("param-table", R.parameters);
  paramTable("hayati-param-table", R.hayati);
  document.body.setAttribute("data-report", "1");
})();

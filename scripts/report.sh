#!/bin/sh
# scripts/report.sh VMM OUTDIR -- the HTML report of `make report` (mk/report.mk).
#
# Pages: OUTDIR/index.html (overview: data sets, which parts are present or missing and why,
# timings) and one page per data set, OUTDIR/<set>.html, with
#   1. the identified coefficients (vmm identify), with standard errors and, for the synthetic
#      wPCC set, the truth model that generated the data;
#   2. the multicollinearity report (vmm identify --report);
#   3. each run's fit: the measured run against the identified model driven by the run's
#      controls (vmm predict --manoeuvre replay:RUN --plot), a compare plot and the position RMSE;
#   4. the turning circle (35 deg) and zigzags predicted by the identified model against the
#      IMO limits (vmm predict --plot), with the track and time series;
#   5. the Monte Carlo summary (percentiles of the metrics); the pictures are on the Monte Carlo
#      page, OUTDIR/montecarlo.html: per data set the band of the turning circle's realisations
#      and the ECDF of each metric of the turning circle and the 10/10 zigzag over the draws, with
#      the 95 % interval and the IMO limit (vmm predict --monte-carlo N --plot FILE writes
#      FILE.ecdf.svg beside FILE.svg);
#   KVLCC2 only:
#   6. the captive fit: measured against predicted Y' and N' of the static captive tests over the
#      drift and the rudder angle (vmm captive --plot, data/kvlcc2/captive);
#   7. the cross-validation: every run held out in turn (vmm cv with the page's identify
#      options, run in the background while the pages are built), predicted against measured
#      overshoots with the 1:1 line and the +-1.5 deg band (vmm plot cv).
# Each page states the conditions of its predictions (the options given to vmm predict: for
# KVLCC2 those of `make kvlcc2`, approach speed 1.18 m/s, constant rev 10.3 1/s, rudder rate
# 16 deg/s); the index lists every predicted manoeuvre's metrics and IMO verdict.
# Data sets: data/wpcc_sim (the demo: runs simulated by vmm from the published wPCC MAVMM) and
# data/kvlcc2/hsva (HSVA KVLCC2 model tests, vendored; VMM_KVLCC2_DATA=DIR reads another copy,
# VMM_SHARED=DIR reads DIR/data/kvlcc2_hsva). Everything derived from them stays under OUTDIR.
# Every step that fails or lacks its input is reported on the page with the reason; the script
# itself fails only when it cannot write the report.
set -u
VMM=${1:-build/vmm}
OUT=${2:-build/report}
KD=${VMM_KVLCC2_DATA:-data/kvlcc2/hsva}
KC=${VMM_KVLCC2_CAPTIVE:-data/kvlcc2/captive}
[ -n "${VMM_SHARED:-}" ] && KD="$VMM_SHARED/data/kvlcc2_hsva" && KC="$VMM_SHARED/data/kvlcc2_captive"
MC_N=${VMM_REPORT_MC:-50}
# the KVLCC2 prediction conditions, those of make kvlcc2 (KVLCC2_PREDICT of mk/kvlcc2.mk)
KPRED=${VMM_KVLCC2_PREDICT:---speed 1.18 --rev 10.3 --rudder-rate 16 --integrator cvode}
# the words of kvlcc2_job's "Predictions, ..." line for the options of vmm predict
kvlcc2_conditions() {
    awk 'BEGIN { for (i = 1; i < ARGC; i += 2) o[ARGV[i]] = ARGV[i + 1]
        g = o["--integrator"] == "rk4" ? "rk4 (step 0.01 s)" : "cvode (rtol 1e-08)"
        printf "approach speed %.2f m/s, constant rev %.1f 1/s (thrust from the propeller model), rudder rate %g deg/s, integrator %s\n", o["--speed"], o["--rev"], o["--rudder-rate"], g; exit }' "$@"
}
DEMO=${VMM_REPORT_DEMO:-data/wpcc_sim}
mkdir -p "$OUT" || exit 1
case $VMM in /*) ;; *) VMM=$(pwd)/$VMM ;; esac

now() { date +%s.%N 2>/dev/null || date +%s; }
T_ALL=$(now)
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
esc() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g'; }
# last lines of a log as the reason of a failure, one line, escaped
reason() { tail -n 4 "$1" 2>/dev/null | tr '\n' ' ' | cut -c1-600 | esc; }

STATUS="$OUT/.status"      # lines: set|part|ok/missing|text
: > "$STATUS"
VERDICTS="$OUT/.verdicts"  # lines: set|manoeuvre|metrics|imo
: > "$VERDICTS"
note() { printf '%s|%s|%s|%s\n' "$1" "$2" "$3" "$4" >> "$STATUS"; }

page_head() { # file title
    cat > "$1" <<EOF
<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>$2</title>
<style>
body { font-family: sans-serif; max-width: 1250px; margin: 1em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
td, th { border: 1px solid #bbb; padding: 2px 8px; text-align: right; font-size: 90%; }
th { background: #eee; } td.l, th.l { text-align: left; }
.missing { color: #a00; } .ok { color: #070; } .pass { color: #070; font-weight: bold; }
.fail { color: #a00; font-weight: bold; }
pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; font-size: 85%; }
img { max-width: 100%; border: 1px solid #ddd; }
</style></head><body>
<h1>$2</h1>
EOF
}
missing_html() { # page part reason
    printf '<p class="missing">Missing: %s</p>\n' "$3" >> "$1"
}

# params file -> HTML table rows (name, value, se, x1000, mark[, truth x1000])
params_table() { # page params [truth]
    awk -v truth="${3:-}" '
    function load(f,   l, a, n) {
        while ((getline l < f) > 0) {
            sub(/^[ \t]+/, "", l); if (l == "" || l ~ /^#/ || l ~ /^model /) continue
            n = split(l, a, /[ \t]+/); tv[a[1]] = a[2] }
    }
    BEGIN { if (truth != "") load(truth)
            printf "<table><tr><th class=\"l\">coefficient</th><th>value</th><th>se</th><th>value &times; 1000</th><th class=\"l\">note</th>%s</tr>\n", truth != "" ? "<th>truth &times; 1000</th>" : "" }
    /^[ \t]*#/ || /^[ \t]*$/ { next }
    $1 == "model" { model = $2; next }
    { mark = ""; if (match($0, /#.*/)) { mark = substr($0, RSTART + 1); sub(/^[ \t]+/, "", mark) }
      se = ($3 != "" && $3 !~ /^#/) ? $3 : ""
      printf "<tr><td class=\"l\">%s</td><td>%.6g</td><td>%s</td><td>%.3f</td><td class=\"l\">%s</td>", $1, $2, se == "" ? "" : sprintf("%.3g", se), 1000 * $2, mark
      if (truth != "") printf "<td>%s</td>", ($1 in tv) ? sprintf("%.3f", 1000 * tv[$1]) : ""
      printf "</tr>\n" }
    END { print "</table>"; if (model != "") printf "<p>model: %s</p>\n", model }' "$2" >> "$1"
}

# the multicollinearity report of `vmm identify --report` as tables (raw text if not recognised)
collinearity_tables() { # page identify-output
    if ! grep -qE '^[XYN]:   VIF' "$2"; then
        echo '<pre>' >> "$1"; grep -iE 'collinear|VIF|condition|correlation|CHOLMOD' "$2" | esc >> "$1"; echo '</pre>' >> "$1"
        return
    fi
    esc < "$2" | awk '
    /^[XYN]: [0-9]+ samples/ {
        d = substr($1, 1, 1); nd++; dof[nd] = d
        line = $0; sub(/^[XYN]: /, "", line)
        n = split(line, w, /[ ,;()]+/)
        for (i = 1; i <= n; i++) {
            if (w[i] == "samples") samp[d] = w[i - 1]
            if (w[i] == "features") feat[d] = w[i - 1]
            if (w[i] == "number" && w[i - 1] == "condition") cond[d] = w[i + 1]
            if (w[i] == "of" && w[i + 1] == "the" && w[i + 2] == "equilibrated" && w[i + 3] == "design") dcond[d] = w[i - 1]
            if (w[i] == "rank") rank[d] = w[i + 1]
        }
        next }
    /^[XYN]:   VIF/ { d = substr($1, 1, 1); for (i = 3; i < NF; i += 2) { nv++; vd[nv] = d; vn[nv] = $i; vv[nv] = $(i + 1) } next }
    /^[XYN]:   correlations/ { d = substr($1, 1, 1); c = $0; sub(/^.*0\.9: */, "", c); corr[d] = c; next }
    /^[XYN]:   CHOLMOD/ { d = substr($1, 1, 1); c = $0; sub(/^[XYN]:   CHOLMOD: */, "", c); chol[d] = c; next }
    /^[XYN]: regression singular/ { d = substr($1, 1, 1); nd++; dof[nd] = d; sing[d] = 1 }
    END {
        print "<table><tr><th class=\"l\">dof</th><th>samples</th><th>features</th><th>condition number</th><th>design matrix</th><th>rank</th><th class=\"l\">correlations |r| &gt; 0.9</th><th class=\"l\">CHOLMOD</th></tr>"
        for (k = 1; k <= nd; k++) { d = dof[k]
            if (sing[d]) { printf "<tr><td class=\"l\">%s</td><td colspan=\"7\" class=\"l missing\">regression singular</td></tr>\n", d; continue }
            printf "<tr><td class=\"l\">%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td class=\"l\">%s</td><td class=\"l\">%s</td></tr>\n", d, samp[d], feat[d], cond[d], dcond[d], rank[d], corr[d], chol[d] }
        print "</table><table><tr><th class=\"l\">dof</th><th class=\"l\">coefficient</th><th>VIF</th></tr>"
        for (k = 1; k <= nv; k++) printf "<tr><td class=\"l\">%s</td><td class=\"l\">%s</td><td%s>%s</td></tr>\n", vd[k], vn[k], (vv[k] + 0 > 10) ? " class=\"fail\"" : "", vv[k]
        print "</table><p>VIF above 10 in red: the coefficient is poorly determined by these runs (collinear with others).</p>"
    }' >> "$1"
}

# the metrics of `vmm predict` as a table: each metric beside its IMO limit, then the verdict
metrics_table() { # page file [truth-metrics-file]
    awk -v truth="${3:-}" '
         BEGIN { if (truth != "") while ((getline l < truth) > 0) { split(l, a, /[ \t]+/); tv[a[1]] = a[2] } }
         /^[ \t]*#/ || NF < 2 { next }
         $1 == "imo" { imo = $2; next }
         { n++; name[n] = $1; val[$1] = $2 }
         END {
             printf "<table><tr><th class=\"l\">metric</th><th>value</th><th>IMO limit</th><th class=\"l\"></th>%s</tr>\n", truth != "" ? "<th>truth model</th>" : ""
             for (i = 1; i <= n; i++) {
                 m = name[i]; if (m ~ /_limit$/) continue
                 unit = (m ~ /overshoot/) ? " [deg]" : (m ~ /rmse|advance|transfer|diameter/ ? " [m]" : "")
                 lim = (m "_limit") in val ? val[m "_limit"] : ""
                 v = val[m] + 0; if (v < 0) v = -v
                 ok = lim == "" ? "" : (v <= lim + 0 ? "<span class=\"pass\">within</span>" : "<span class=\"fail\">exceeds</span>")
                 printf "<tr><td class=\"l\">%s%s</td><td>%s</td><td>%s</td><td class=\"l\">%s</td>", m, unit, val[m], lim, ok
                 if (truth != "") printf "<td>%s</td>", (m in tv) ? tv[m] : ""
                 printf "</tr>\n"
             }
             if (imo != "") printf "<tr><td class=\"l\">IMO (MSC.137(76))</td><td colspan=\"3\" class=\"l %s\">%s</td>%s</tr>\n", imo == "pass" ? "pass" : (imo == "fail" ? "fail" : ""), imo, truth != "" ? "<td>" tv["imo"] "</td>" : ""
             print "</table>"
         }' "$2" >> "$1"
}

# ---------------------------------------------------------------- one data set
# do_set NAME TITLE SHIP TRUTH(params or "") COVPRESET IDENT_EXTRA HOLDOUT(case pattern)
#        PREDICT_OPTS(conditions of the predictions) CONDITIONS(their description) RUN.csv...
do_set() {
    name=$1; title=$2; ship=$3; truth=$4; cov=$5; extra=$6; holdout=$7; pred=$8; cond=$9; shift 9
    captive=$CAPTIVE
    d="$OUT/$name"; mkdir -p "$d"
    page="$OUT/$name.html"
    page_head "$page" "$title"
    T_SET=$(now)
    printf '<p><a href="index.html">&larr; report index</a> &middot; ship file %s &middot; %d runs</p>\n' "$ship" "$#" >> "$page"
    printf '<p><b>Prediction conditions</b> (sections 4 and 5): %s; <code>vmm predict %s --dt 0.05</code> (Monte Carlo: --dt 0.1).</p>\n' "$(printf '%s' "$cond" | esc)" "$(printf '%s' "${pred:-(defaults of the ship file)}" | esc)" >> "$page"

    # 1 + 2: identification with the multicollinearity report
    params="$d/identified.params"
    echo '<h2>1. Identified coefficients</h2>' >> "$page"
    T=$(now)
    # held-out runs (basename matching $holdout) are predicted, not used in the identification
    train=""; held=""
    for run in "$@"; do
        case $(basename "$run" .csv) in $holdout) held="$held $(basename "$run" .csv)" ;; *) train="$train $run" ;; esac
    done
    [ -z "$train" ] && { train="$*"; held=""; }
    if "$VMM" identify --ship "$ship" --model mavmm --covariances "$cov" $extra --report $train \
           --out "$params" > "$d/identify.txt" 2> "$d/identify.log"; then
        note "$name" "identification" ok "$(elapsed "$T") s"
        printf '<p>vmm identify --model mavmm --covariances %s %s --report from %d runs: %s s.' "$cov" "$extra" "$(echo $train | wc -w)" "$(elapsed "$T")" >> "$page"
        [ -n "$held" ] && printf ' Held out (predicted, not identified from):%s.' "$held" >> "$page"
        [ -n "$truth" ] && printf ' The truth column is the model that generated the runs (%s).' "$truth" >> "$page"
        echo '</p>' >> "$page"
        params_table "$page" "$params" "$truth"
        head -n 1 "$d/identify.txt" | grep '^#' | esc | sed 's/^/<p>/; s/$/<\/p>/' >> "$page"
        echo '<h2>2. Multicollinearity</h2><p>Per regression (X, Y, N; uncentred, no intercept): the condition number of the equilibrated normal matrix, the variance inflation factor of each coefficient, the feature pairs correlated above |r| = 0.9 and the CHOLMOD cross-check (vmm identify --report).</p>' >> "$page"
        collinearity_tables "$page" "$d/identify.txt"
        if ! grep -qiE 'VIF|condition' "$d/identify.txt"; then
            note "$name" "multicollinearity" missing "vmm identify --report printed no VIF / condition number"
        else note "$name" "multicollinearity" ok ""; fi
    else
        r=$(reason "$d/identify.log")
        note "$name" "identification" missing "vmm identify failed: $r"
        note "$name" "multicollinearity" missing "needs the identification"
        missing_html "$page" identify "vmm identify failed: $r"
        echo '<h2>2. Multicollinearity</h2>' >> "$page"
        missing_html "$page" collinearity "needs the identification (above)"
        params=""
    fi

    # 3: fits
    echo '<h2>3. Fit of each run</h2>' >> "$page"
    if [ -z "$params" ]; then
        missing_html "$page" fit "needs the identified model"
        note "$name" "fits" missing "needs the identified model"
    else
        echo '<p>The measured run (black) against the identified MAVMM driven by the run'"'"'s controls from its first state (<code>vmm predict --manoeuvre replay:RUN.csv --plot</code>). RMSE: root mean square of the distance between measured and simulated positions.</p>' >> "$page"
        echo '<table><tr><th class="l">run</th><th>samples</th><th>RMSE [m]</th></tr>' > "$d/fits.tmp"
        nok=0; nbad=0; fails=""; rm -f "$d/fits.img"
        for run in "$@"; do
            b=$(basename "$run" .csv)
            if "$VMM" predict --ship "$ship" --params "$params" --manoeuvre "replay:$run" \
                   --plot "$d/fit_$b.svg" > "$d/fit_$b.txt" 2> "$d/fit_$b.log"; then
                nok=$((nok + 1))
                e=$(awk '$1 == "rmse" { print $2 }' "$d/fit_$b.txt")
                rows=$(grep -cvE '^[[:space:]]*(#|$)' "$run"); rows=$((rows - 1))
                hn=""; case " $held " in *" $b "*) hn=" (held out)" ;; esac
                printf '<tr><td class="l"><a href="#fit_%s">%s</a>%s</td><td>%s</td><td>%s</td></tr>\n' "$b" "$b" "$hn" "$rows" "${e:-n/a}" >> "$d/fits.tmp"
                printf '<h3 id="fit_%s">%s</h3><img src="%s/fit_%s.svg" alt="fit of %s">\n' "$b" "$b" "$name" "$b" "$b" >> "$d/fits.img"
            else
                nbad=$((nbad + 1)); fails="$fails $b: $(reason "$d/fit_$b.log")"
                printf '<tr><td class="l">%s</td><td colspan="2" class="missing">%s</td></tr>\n' "$b" "$(reason "$d/fit_$b.log")" >> "$d/fits.tmp"
            fi
        done
        echo '</table>' >> "$d/fits.tmp"
        cat "$d/fits.tmp" >> "$page"; [ -f "$d/fits.img" ] && cat "$d/fits.img" >> "$page"
        rm -f "$d/fits.tmp" "$d/fits.img"
        if [ $nbad -eq 0 ]; then note "$name" "fits" ok "$nok runs"
        else note "$name" "fits" missing "$nbad of $# runs failed:$fails"; fi
    fi

    # 4: manoeuvres against IMO
    echo '<h2>4. Turning circle and zigzags against the IMO limits</h2>' >> "$page"
    printf '<p>Conditions: %s (<code>%s</code>).</p>\n' "$(printf '%s' "$cond" | esc)" "$(printf '%s' "${pred:-defaults}" | esc)" >> "$page"
    if [ -z "$params" ]; then
        missing_html "$page" imo "needs the identified model"
        note "$name" "IMO manoeuvres" missing "needs the identified model"
    else
        okm=0; badm=""
        [ -n "$PRED_NOTE" ] && printf '<p>%s</p>\n' "$(printf '%s' "$PRED_NOTE" | esc)" >> "$page"
        echo "report: $name predictions: $PRED_TEXT"
        for m in turning:35 zigzag:10/10 zigzag:20/20; do
            tag=$(echo "$m" | tr ':/' '__')
            printf '<h3>%s</h3>\n' "$m" >> "$page"
            if "$VMM" predict --ship "$ship" --params "$params" --manoeuvre "$m" $pred --dt 0.05 --plot "$d/$tag.svg" \
                   > "$d/$tag.txt" 2> "$d/$tag.log"; then
                okm=$((okm + 1))
                printf '%s|%s|%s|%s\n' "$name" "$m" "$(awk '$1 != "imo" && $1 !~ /_limit$/ { printf "%s %.4g; ", $1, $2 }' "$d/$tag.txt")" \
                    "$(awk '$1 == "imo" { print $2 }' "$d/$tag.txt")" >> "$VERDICTS"
                tm=""
                if [ -n "$truth" ] && "$VMM" predict --ship "$ship" --params "$truth" --manoeuvre "$m" $pred \
                       > "$d/${tag}_truth.txt" 2>> "$d/$tag.log"; then tm="$d/${tag}_truth.txt"; fi
                metrics_table "$page" "$d/$tag.txt" "$tm"
                printf '<img src="%s/%s.svg" alt="%s">\n' "$name" "$tag" "$m" >> "$page"
            else
                badm="$badm $m: $(reason "$d/$tag.log")"
                missing_html "$page" "$m" "vmm predict failed: $(reason "$d/$tag.log")"
            fi
        done
        if [ -z "$badm" ]; then note "$name" "IMO manoeuvres" ok "turning circle, zigzag 10/10, 20/20"
        else note "$name" "IMO manoeuvres" missing "$badm"; fi
    fi

    # 5: Monte Carlo (the pictures on the Monte Carlo page, assembled from $OUT/.mc_$name)
    echo '<h2>5. Monte Carlo</h2>' >> "$page"
    mcf="$OUT/.mc_$name"
    printf '<h2 id="%s">%s</h2>\n' "$name" "$(printf '%s' "$title" | esc)" > "$mcf"
    if [ -z "$params" ]; then
        missing_html "$page" mc "needs the identified model"
        missing_html "$mcf" mc "needs the identified model"
        note "$name" "Monte Carlo" missing "needs the identified model"
    else
        printf '<p>%s coefficient vectors drawn from the regression covariance (<code>vmm predict --monte-carlo %s</code>), conditions: %s. Pictures: the <a href="montecarlo.html#%s">Monte Carlo page</a>.</p>\n' "$MC_N" "$MC_N" "$(printf '%s' "$cond" | esc)" "$name" >> "$page"
        printf '<p>%s coefficient vectors drawn from the regression covariance, conditions: %s (<a href="%s.html">%s page</a>).</p>\n' "$MC_N" "$(printf '%s' "$cond" | esc)" "$name" "$name" >> "$mcf"
        mcbad=""
        for m in turning:35 zigzag:10/10; do
            tag=mc_$(echo "$m" | tr ':/' '__')
            if "$VMM" predict --ship "$ship" --params "$params" --manoeuvre "$m" $pred --dt 0.1 --monte-carlo "$MC_N" \
                   --plot "$d/$tag.svg" > "$d/$tag.txt" 2> "$d/$tag.log" && [ -s "$d/$tag.ecdf.svg" ]; then
                printf '<h3>%s</h3><pre>' "$m" >> "$page"
                esc < "$d/$tag.txt" >> "$page"
                echo '</pre>' >> "$page"
                printf '<h3>%s</h3>\n' "$m" >> "$mcf"
                printf '<p>Every realisation'"'"'s track (grey) around the nominal, and the band from the smallest to the largest realisation over time.</p><img src="%s/%s.svg" alt="Monte Carlo band %s">\n' "$name" "$tag" "$m" >> "$mcf"
                printf '<p>The ECDF of each metric over the draws (fraction of the draws at or below a value): the 95 %% interval shaded (the 2.5 and 97.5 percentiles printed by vmm predict), the nominal prediction dashed, the IMO limit red (an arrow at the edge when it is off the scale). Draws: <a href="%s/%s.draws.csv">%s.draws.csv</a>.</p><img src="%s/%s.ecdf.svg" alt="ECDF %s">\n' "$name" "$tag" "$tag" "$name" "$tag" "$m" >> "$mcf"
            else
                r=$(reason "$d/$tag.log")
                mcbad="$mcbad $m: $r"
                missing_html "$page" mc "vmm predict --monte-carlo ($m) failed: $r"
                missing_html "$mcf" mc "vmm predict --monte-carlo ($m) failed: $r"
            fi
        done
        if [ -z "$mcbad" ]; then note "$name" "Monte Carlo" ok "$MC_N draws each: turning circle, zigzag 10/10"
        else note "$name" "Monte Carlo" missing "$mcbad"; fi
    fi

    # 6 + 7 (KVLCC2): the captive fit and the cross-validation
    if [ -n "$captive" ]; then
        echo '<h2>6. Captive fit</h2>' >> "$page"
        if [ -z "$params" ]; then
            missing_html "$page" captive "needs the identified model"
            note "$name" "captive fit" missing "needs the identified model"
        elif [ ! -f "$captive/captive.csv" ]; then
            missing_html "$page" captive "$captive/captive.csv not present"
            note "$name" "captive fit" missing "$captive/captive.csv not present"
        else
            ow=""; [ -f "$captive/open_water_characteristics_captive.csv" ] && ow="--open-water $captive/open_water_characteristics_captive.csv"
            if "$VMM" captive --ship "$ship" --params "$params" "$captive/captive.csv" $ow --plot "$d/captive.svg" \
                   > "$d/captive.txt" 2> "$d/captive.log" && [ -s "$d/captive.svg" ]; then
                printf '<p>The identified model (section 1, from the free-running runs only) at the conditions of the %s static captive tests of %s (<code>vmm captive --plot</code>): measured (circles) and predicted (crosses) Y'"'"' and N'"'"' over the drift angle (tests at &delta; = 0; the drift + rudder tests apart) and over the rudder angle (tests at &beta; = 0; the other carriage speeds apart). RMS error over RMS measured force: ' "$(grep -cvE '^(#|rms_)' "$d/captive.txt")" "$(printf '%s' "$captive" | esc)" >> "$page"
                awk '/^rms_error_/ { d = substr($1, 11, 1); printf "%s%s&prime; %.1f %%", n++ ? ", " : "", d, 100 * $2 } END { print ".</p>" }' "$d/captive.txt" >> "$page"
                printf '<img src="%s/captive.svg" alt="captive fit">\n' "$name" >> "$page"
                note "$name" "captive fit" ok "$(awk '/^rms_error_/ { printf "%s %.3g ", $1, $2 }' "$d/captive.txt")"
            else
                r=$(reason "$d/captive.log")
                missing_html "$page" captive "vmm captive failed: $r"
                note "$name" "captive fit" missing "vmm captive failed: $r"
            fi
        fi
        echo '<h2>7. Cross-validation</h2>' >> "$page"
        if [ -n "$CV_PID" ]; then wait "$CV_PID"; cv_rc=$?; CV_PID=""; else cv_rc=1; fi
        CV_TIME=$(cat "$d/cv.time" 2>/dev/null)
        if [ "$cv_rc" -eq 0 ] && "$VMM" plot cv "$d/cv.txt" --out "$d/cv.svg" > /dev/null 2> "$d/cv_plot.log"; then
            printf '<p>Leave-one-run-out (<code>vmm cv</code> with the identify options of section 1, %s s in the background): each run predicted by the model identified on the others; its overshoots measured on the run against the closed-loop zigzag at the run'"'"'s approach (red) and the replay of its rudder (blue), with the 1:1 line and the &plusmn;1.5 deg band.</p><pre>' "$CV_TIME" >> "$page"
            esc < "$d/cv.txt" >> "$page"
            printf '</pre><img src="%s/cv.svg" alt="cross-validation">\n' "$name" >> "$page"
            note "$name" "cross-validation" ok "$(awk '$1 == "cv_overshoot_max_error_deg" { printf "max overshoot error %s deg", $2 }' "$d/cv.txt")"
        else
            r="vmm cv failed: $(reason "$d/cv.log")"
            [ "$cv_rc" -eq 0 ] && r="vmm plot cv failed: $(reason "$d/cv_plot.log")"
            missing_html "$page" cv "$r"
            note "$name" "cross-validation" missing "$r"
        fi
    fi
    printf '<p>This page took %s s.</p></body></html>\n' "$(elapsed "$T_SET")" >> "$page"
    note "$name" "time" ok "$(elapsed "$T_SET") s"
}

# ---------------------------------------------------------------- data sets
SETS=""
CAPTIVE=""; CV_PID=""; CV_TIME=""
# The two data sets are built side by side in the background (each its notes and verdicts in
# files of its own, joined in order afterwards), and the KVLCC2 cross-validation (13
# identifications, the longest part) beside its page.
MAIN_STATUS=$STATUS; MAIN_VERDICTS=$VERDICTS
for s in wpcc_sim kvlcc2; do : > "$OUT/.status.$s"; : > "$OUT/.verdicts.$s"; done
PIDS=""
STATUS="$OUT/.status.wpcc_sim"; VERDICTS="$OUT/.verdicts.wpcc_sim"
if ls "$DEMO"/*.csv > /dev/null 2>&1; then
    SETS="$SETS wpcc_sim"
    truth=""; [ -f data/wpcc_mavmm.params ] && truth=data/wpcc_mavmm.params
    PRED=""; PRED_TEXT="the ship file's approach speed and rudder rate, thrust solved for the approach speed, integrator cvode (rtol 1e-08)"; PRED_NOTE=""
    do_set wpcc_sim "wPCC (synthetic demo data, $DEMO)" data/wpcc.ship "$truth" wpcc "--output-error" 'turning*' \
        "$PRED" "$PRED_TEXT" "$DEMO"/*.csv > "$OUT/.out.wpcc_sim" &
    PIDS="$PIDS $!"
else
    note wpcc_sim "data" missing "$DEMO/*.csv not found (the demo runs simulated by vmm)"
fi
STATUS="$OUT/.status.kvlcc2"; VERDICTS="$OUT/.verdicts.kvlcc2"
if ls "$KD"/*.dat > /dev/null 2>&1; then
    mkdir -p "$OUT/kvlcc2/runs"
    conv_bad=""
    for f in "$KD"/HSVA_CPMC_KVLCC2_Z_*.dat; do
        b=$(basename "$f" .dat)
        "$VMM" convert --from hsva "$f" --out "$OUT/kvlcc2/runs/$b.csv" > "$OUT/kvlcc2/runs/$b.log" 2>&1 ||
            { conv_bad="$conv_bad $b: $(reason "$OUT/kvlcc2/runs/$b.log")"; rm -f "$OUT/kvlcc2/runs/$b.csv"; }
    done
    if ls "$OUT"/kvlcc2/runs/*.csv > /dev/null 2>&1; then
        [ -n "$conv_bad" ] && note kvlcc2 "conversion" missing "vmm convert failed for$conv_bad"
        SETS="$SETS kvlcc2"
        kextra=""
        head -n 40 "$OUT"/kvlcc2/runs/*.csv 2>/dev/null | grep -q 'rev' && kextra="--thrust-from-rev"
        PRED=$KPRED; PRED_TEXT=$(kvlcc2_conditions $KPRED)
        PRED_NOTE="The same conditions as make kvlcc2. Its model differs: make kvlcc2 identifies the propeller model (K_T, wake) from the data and the MAVMM with the identification pipeline; this page's model is vmm identify's on the ship file's propeller model."
        (
            ( T=$(now); "$VMM" cv --ship data/kvlcc2.ship --model mavmm --covariances kvlcc2 $kextra "$OUT"/kvlcc2/runs/*.csv \
                  > "$OUT/kvlcc2/cv.txt" 2> "$OUT/kvlcc2/cv.log"; rc=$?; elapsed "$T" > "$OUT/kvlcc2/cv.time"; exit $rc ) &
            CV_PID=$!
            CAPTIVE=$KC
            do_set kvlcc2 "KVLCC2 (HSVA model tests, $KD)" data/kvlcc2.ship "" kvlcc2 "$kextra" '' "$PRED" "$PRED_TEXT" \
                "$OUT"/kvlcc2/runs/*.csv
        ) > "$OUT/.out.kvlcc2" &
        PIDS="$PIDS $!"
    else
        note kvlcc2 "data" missing "vmm convert --from hsva failed for every file:$conv_bad"
    fi
else
    note kvlcc2 "data" missing "$KD not present"
fi
for p in $PIDS; do wait "$p"; done
STATUS=$MAIN_STATUS; VERDICTS=$MAIN_VERDICTS
for s in wpcc_sim kvlcc2; do
    cat "$OUT/.status.$s" >> "$STATUS"; cat "$OUT/.verdicts.$s" >> "$VERDICTS"
    [ -f "$OUT/.out.$s" ] && cat "$OUT/.out.$s"
    rm -f "$OUT/.status.$s" "$OUT/.verdicts.$s" "$OUT/.out.$s"
done

# ---------------------------------------------------------------- Monte Carlo page
mcp="$OUT/montecarlo.html"
page_head "$mcp" "vmm report: Monte Carlo"
echo '<p><a href="index.html">&larr; report index</a></p><p>The spread of the predicted manoeuvres from the uncertainty of the identified coefficients: coefficient vectors drawn from their covariance (the regression'"'"'s, kept beside the parameter file), each draw simulated like the nominal prediction. An ECDF rather than a histogram: with tens of draws no bin width to choose, every draw visible, the 2.5 and 97.5 percentiles where the curve crosses 0.025 and 0.975, and the fraction of draws beyond an IMO limit read at the limit line.</p>' >> "$mcp"
for s in $SETS; do [ -f "$OUT/.mc_$s" ] && cat "$OUT/.mc_$s" >> "$mcp"; rm -f "$OUT/.mc_$s"; done
[ -z "$SETS" ] && echo '<p class="missing">no data set available</p>' >> "$mcp"
echo '</body></html>' >> "$mcp"

# ---------------------------------------------------------------- index
idx="$OUT/index.html"
page_head "$idx" "vmm report"
printf '<p>Built by <code>make report</code> on %s with %s.</p>\n' "$(date -u '+%Y-%m-%d %H:%M UTC')" "$VMM" >> "$idx"
echo '<h2>Data sets</h2><ul>' >> "$idx"
for s in $SETS; do printf '<li><a href="%s.html">%s</a></li>\n' "$s" "$s" >> "$idx"; done
[ -z "$SETS" ] && echo '<li class="missing">none available</li>' >> "$idx"
echo '<li><a href="montecarlo.html">Monte Carlo</a>: the spread of every data set'"'"'s turning circle and 10/10 zigzag (ECDF of the metrics, IMO limits)</li>' >> "$idx"
echo '</ul><h2>IMO verdicts (MSC.137(76)) of the predicted manoeuvres</h2>' >> "$idx"
if [ -s "$VERDICTS" ]; then
    echo '<table><tr><th class="l">data set</th><th class="l">manoeuvre</th><th class="l">metrics [m, deg]</th><th class="l">IMO</th></tr>' >> "$idx"
    while IFS='|' read -r s m met v; do
        printf '<tr><td class="l"><a href="%s.html">%s</a></td><td class="l">%s</td><td class="l">%s</td><td class="l %s">%s</td></tr>\n' "$s" "$s" "$m" "$met" "$v" "${v:-n/a}" >> "$idx"
    done < "$VERDICTS"
    echo '</table>' >> "$idx"
else
    echo '<p class="missing">no manoeuvre predicted (see the parts below)</p>' >> "$idx"
fi
echo '<h2>Parts of the report</h2><table><tr><th class="l">data set</th><th class="l">part</th><th class="l">status</th><th class="l">detail</th></tr>' >> "$idx"
while IFS='|' read -r s p st txt; do
    [ "$p" = time ] && continue
    cls=ok; [ "$st" = ok ] || cls=missing
    printf '<tr><td class="l">%s</td><td class="l">%s</td><td class="l %s">%s</td><td class="l">%s</td></tr>\n' "$s" "$p" "$cls" "$st" "$(printf '%s' "$txt" | esc)" >> "$idx"
done < "$STATUS"
echo '</table><h2>Time</h2><ul>' >> "$idx"
grep '|time|' "$STATUS" | while IFS='|' read -r s p st txt; do printf '<li>%s: %s</li>\n' "$s" "$txt" >> "$idx"; done
printf '<li>total: %s s</li></ul></body></html>\n' "$(elapsed "$T_ALL")" >> "$idx"
nmiss=$(grep -c '|missing|' "$STATUS")
echo "report: $idx ($(elapsed "$T_ALL") s; $nmiss part(s) missing, listed in the index)"
rm -f "$STATUS" "$VERDICTS"
# the gnuplot scripts hold every sample (%.17g) and would be most of the report's size: not kept
# (vmm predict --plot FILE.svg writes FILE.gp beside the picture)
find "$OUT" -name '*.gp' -type f -exec rm -f {} +
exit 0

// tests/lcm/DecodeLog.java LOG -- prints every vmm.filtered_state_t of an LCM log (channel
// VMM_STATE): time [s] = utime / 1e6, x[0..5], nis, status; read with Debian's lcm.jar
// (lcm.logging.Log), decoded by the classes of vmm-lcm.jar.
import java.io.EOFException;
import lcm.logging.Log;
import vmm.filtered_state_t;

public class DecodeLog {
    public static void main(String[] args) throws Exception {
        Log log = new Log(args[0], "r");
        while (true) {
            Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException e) {
                break;
            }
            if (!ev.channel.equals("VMM_STATE")) continue;
            filtered_state_t m = new filtered_state_t(ev.data);
            StringBuilder sb = new StringBuilder(Double.toString(m.utime / 1e6));
            for (double v : m.x) sb.append(' ').append(Double.toString(v));
            sb.append(' ').append(Double.toString(m.nis)).append(' ').append(m.status);
            System.out.println(sb);
        }
        log.close();
    }
}

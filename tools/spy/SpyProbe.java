package lcm.spy;

// SpyProbe: runs lcm-spy (lcm.spy.Spy, the very class the lcm-spy script starts) inside this JVM
// and reports what its window holds, so that a headless test can check it without OCR:
//   - the LCM types lcm-spy found on the CLASSPATH (its LCMTypeDatabase, fingerprint -> class),
//   - per channel of its table: the type it decodes the channel with, messages received,
//     undecodable count (Spy.MySubscriber decodes every message with the class it found by
//     fingerprint, and counts a failure in "Undecodable"), and the fields of the last decoded
//     message (ChannelData.last, the object lcm-spy's structure viewer shows).
// It can open lcm-spy's structure viewer of every channel and save a screenshot of the X screen
// (java.awt.Robot, like `import -window root`; falls back to painting the windows).
//
// It lives in package lcm.spy (lcm.jar is not sealed) because Spy keeps its table and type
// database package-private; it uses no other API than lcm-spy's own classes.
//
// usage: java -cp lcm.jar:jchart2d...:damperctl_msgs.jar:damperctl_spy_probe.jar lcm.spy.SpyProbe
//          [--lcm-url URL] [--seconds S] [--viewers] [--screenshot FILE.png] [--json FILE]
// Prints "SPYPROBE READY" on stdout once lcm-spy subscribes; takes the snapshot after S seconds
// (default 5) or as soon as a line arrives on stdin (or stdin closes), then exits 0.

import java.awt.Component;
import java.awt.Container;
import java.awt.Frame;
import java.awt.Graphics2D;
import java.awt.GraphicsEnvironment;
import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.image.BufferedImage;
import java.io.BufferedReader;
import java.io.File;
import java.io.FileOutputStream;
import java.io.InputStreamReader;
import java.io.OutputStreamWriter;
import java.io.PrintWriter;
import java.lang.reflect.Array;
import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.List;
import java.util.Map;
import java.util.TreeMap;
import java.util.concurrent.CountDownLatch;
import java.util.concurrent.TimeUnit;

import javax.imageio.ImageIO;
import javax.swing.JFrame;
import javax.swing.JTable;
import javax.swing.SwingUtilities;

public class SpyProbe
{
    public static void main(String[] args) throws Exception
    {
        String url = "udpm://239.255.76.67:7667?ttl=0";
        double seconds = 5.0;
        boolean viewers = false;
        String screenshot = null, json = null;
        for (int i = 0; i < args.length; i++) {
            String a = args[i];
            if (a.equals("--lcm-url") && i + 1 < args.length) url = args[++i];
            else if (a.startsWith("--lcm-url=")) url = a.substring(10);
            else if (a.equals("--seconds") && i + 1 < args.length) seconds = Double.parseDouble(args[++i]);
            else if (a.equals("--viewers")) viewers = true;
            else if (a.equals("--screenshot") && i + 1 < args.length) screenshot = args[++i];
            else if (a.equals("--json") && i + 1 < args.length) json = args[++i];
            else {
                System.err.println("SpyProbe: unknown argument " + a);
                System.exit(2);
            }
        }
        if (GraphicsEnvironment.isHeadless()) {
            System.err.println("SpyProbe: no X display (DISPLAY unset?): run it under Xvfb");
            System.exit(3);
        }

        Spy.WindowTitleOptions title = new Spy.WindowTitleOptions();
        title.showURL = true;
        final Spy spy = new Spy(url, title);   // what `lcm-spy --lcm-url URL --title-url` does
        System.out.println("SPYPROBE READY " + url);
        System.out.flush();

        // wait for the caller (a line or EOF on stdin) or the time limit
        final CountDownLatch go = new CountDownLatch(1);
        Thread stdin = new Thread(() -> {
            try {
                new BufferedReader(new InputStreamReader(System.in)).readLine();
            } catch (Exception e) { /* EOF or error: go */ }
            go.countDown();
        });
        stdin.setDaemon(true);
        stdin.start();
        go.await((long) (seconds * 1000), TimeUnit.MILLISECONDS);

        List<ChannelData> channels;
        synchronized (spy.channelList) {
            channels = new ArrayList<>(spy.channelList);
        }
        // the report first: counts and decoded messages as they are now. (Opening structure viewers
        // while messages flow can make lcm-spy count spurious "undecodable" messages: its handler
        // counts a NullPointerException thrown by a viewer being built as a decode error.)
        String report = report(spy, url, channels);
        if (viewers || screenshot != null) {
            layoutWindows(spy, channels);
            Thread.sleep(1500);   // the viewers repaint from their own timers; HzThread updates once a second
        }
        // after the viewers: lcm-spy's undecodable counts again (see above), for the record
        StringBuilder after = new StringBuilder(", \"undecodable_after_viewers\": {");
        for (int i = 0; i < channels.size(); i++) {
            after.append(i == 0 ? "" : ", ").append(q(channels.get(i).name)).append(": ").append(channels.get(i).nerrors);
        }
        report = report.substring(0, report.length() - 1) + after.append("}}");
        if (json != null) {
            try (PrintWriter w = new PrintWriter(new OutputStreamWriter(new FileOutputStream(json), StandardCharsets.UTF_8))) {
                w.println(report);
            }
        } else {
            System.out.println(report);
        }
        if (screenshot != null) {
            BufferedImage img = capture();
            ImageIO.write(img, "png", new File(screenshot));
        }
        System.out.println("SPYPROBE DONE");
        System.out.flush();
        System.exit(0);
    }

    /** The main window on top-left, one structure viewer per channel tiled below and beside it. */
    static void layoutWindows(Spy spy, List<ChannelData> channels) throws Exception
    {
        SwingUtilities.invokeAndWait(() -> {
            for (Frame f : Frame.getFrames()) {
                if (f.getTitle().startsWith("LCM Spy")) f.setBounds(0, 0, 900, 230);
            }
            String[] order = {"RUN_INFO", "SENSORS", "COMMANDS", "CONTROLLER_STATUS", "TRUTH"};
            int k = 0;
            for (String name : order) {
                for (ChannelData cd : channels) {
                    if (!cd.name.equals(name) || cd.cls == null) continue;
                    spy.createViewer(cd);
                    if (name.equals("TRUTH")) {
                        cd.viewerFrame.setBounds(905, 0, 445, 840);
                    } else {
                        cd.viewerFrame.setBounds((k % 2) * 452, 235 + (k / 2) * 305, 450, 300);
                        k++;
                    }
                }
            }
        });
    }

    static BufferedImage capture() throws Exception
    {
        Rectangle screen = GraphicsEnvironment.getLocalGraphicsEnvironment().getMaximumWindowBounds();
        try {
            return new Robot().createScreenCapture(screen);
        } catch (Exception e) {   // no XTEST: paint the windows ourselves
            System.err.println("SpyProbe: Robot unavailable (" + e + "), painting the windows instead");
            BufferedImage img = new BufferedImage(screen.width, screen.height, BufferedImage.TYPE_INT_RGB);
            Graphics2D g = img.createGraphics();
            for (Frame f : Frame.getFrames()) {
                if (!f.isShowing()) continue;
                Graphics2D gf = (Graphics2D) g.create(f.getX(), f.getY(), f.getWidth(), f.getHeight());
                f.paintAll(gf);
                gf.dispose();
            }
            g.dispose();
            return img;
        }
    }

    /** The table lcm-spy shows, read back from its JTable (what is on screen, not our own decoding). */
    static List<String[]> tableRows()
    {
        List<String[]> rows = new ArrayList<>();
        for (Frame f : Frame.getFrames()) {
            if (!f.getTitle().startsWith("LCM Spy")) continue;
            JTable t = findTable(f);
            if (t == null) continue;
            for (int r = 0; r < t.getRowCount(); r++) {
                String[] row = new String[t.getColumnCount()];
                for (int c = 0; c < row.length; c++) row[c] = String.valueOf(t.getValueAt(r, c));
                rows.add(row);
            }
        }
        return rows;
    }

    static JTable findTable(Container c)
    {
        for (Component k : c.getComponents()) {
            if (k instanceof JTable) return (JTable) k;
            if (k instanceof Container) {
                JTable t = findTable((Container) k);
                if (t != null) return t;
            }
        }
        return null;
    }

    static String report(Spy spy, String url, List<ChannelData> channels) throws Exception
    {
        StringBuilder b = new StringBuilder();
        b.append("{\"lcm_url\": ").append(q(url));
        // every type lcm-spy's LCMTypeDatabase found on the CLASSPATH
        TreeMap<String, String> types = new TreeMap<>();
        for (Map.Entry<Long, Class> e : spy.handlers.classes.entrySet()) {
            types.put(e.getValue().getName(), String.format("%016x", e.getKey()));
        }
        b.append(",\n \"types\": {");
        boolean first = true;
        for (Map.Entry<String, String> e : types.entrySet()) {
            b.append(first ? "" : ", ").append(q(e.getKey())).append(": ").append(q(e.getValue()));
            first = false;
        }
        b.append("}");
        b.append(",\n \"channels\": {");
        first = true;
        for (ChannelData cd : channels) {
            b.append(first ? "\n  " : ",\n  ").append(q(cd.name)).append(": {");
            first = false;
            b.append("\"class\": ").append(cd.cls == null ? "null" : q(cd.cls.getName()));
            b.append(", \"fingerprint\": ").append(q(String.format("%016x", cd.fingerprint)));
            b.append(", \"received\": ").append(cd.nreceived);
            b.append(", \"undecodable\": ").append(cd.nerrors);
            b.append(", \"last\": ").append(describe(cd.last));
            b.append("}");
        }
        b.append("},\n \"table\": [");
        first = true;
        for (String[] row : tableRows()) {
            b.append(first ? "" : ", ").append("[");
            for (int c = 0; c < row.length; c++) b.append(c == 0 ? "" : ", ").append(q(row[c]));
            b.append("]");
            first = false;
        }
        b.append("]}");
        return b.toString();
    }

    /** Public instance fields of a decoded message: scalars, strings (cut), arrays (first 8). */
    static String describe(Object o) throws Exception
    {
        if (o == null) return "null";
        StringBuilder b = new StringBuilder("{");
        boolean first = true;
        for (Field f : o.getClass().getFields()) {
            if (Modifier.isStatic(f.getModifiers())) continue;
            Object v = f.get(o);
            b.append(first ? "" : ", ").append(q(f.getName())).append(": ");
            first = false;
            if (v == null) b.append("null");
            else if (v.getClass().isArray()) {
                b.append("[");
                int n = Math.min(Array.getLength(v), 8);
                for (int i = 0; i < n; i++) b.append(i == 0 ? "" : ", ").append(scalar(Array.get(v, i)));
                b.append("]");
            } else if (v instanceof String) {
                String s = (String) v;
                b.append(q(s.length() > 200 ? s.substring(0, 200) + "..." : s));
            } else b.append(scalar(v));
        }
        return b.append("}").toString();
    }

    static String scalar(Object v)
    {
        if (v instanceof Double || v instanceof Float) {
            double d = ((Number) v).doubleValue();
            return Double.isFinite(d) ? Double.toString(d) : q(Double.toString(d));
        }
        if (v instanceof Number || v instanceof Boolean) return v.toString();
        return q(String.valueOf(v));
    }

    static String q(String s)
    {
        StringBuilder b = new StringBuilder("\"");
        for (char c : s.toCharArray()) {
            if (c == '"' || c == '\\') b.append('\\').append(c);
            else if (c < 0x20) b.append(String.format("\\u%04x", (int) c));
            else b.append(c);
        }
        return b.append('"').toString();
    }
}
